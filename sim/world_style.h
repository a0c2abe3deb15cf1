#pragma once
// The look and layout rules of one city area. Drawn from an area seed, so that drives of the same
// area share a style (the paper's same-area split) and another area looks different (cross-area).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace pidloc::sim {

struct WorldStyle {
  // Palettes, linear RGB in [0, 1].
  Eigen::Vector3f asphalt, marking, sidewalk, kerb, grass, field, soil, trunk, foliage, conifer,
      hedge;
  std::vector<Eigen::Vector3f> facades, roofs, cars;

  // Streets.
  float lane_width = 3.5f;                    // m; the vehicle drives in the right of two lanes
  float parking_width = 2.0f;                 // m of parking strip beyond each lane (0: none)
  float sidewalk_width = 2.5f;                // m
  float dash_length = 3.0f, dash_gap = 6.0f;  // centre line
  float texture_contrast = 0.15f;             // amplitude of albedo noise

  // Buildings.
  float building_frontage = 0.7f;  // fraction of the street front occupied by buildings
  float setback_min = 1.0f, setback_max = 6.0f;
  float length_min = 8.0f, length_max = 24.0f, depth_min = 8.0f, depth_max = 16.0f;
  float height_min = 5.0f, height_max = 18.0f;
  float gable_probability = 0.4f;
  float window_spacing = 3.0f;
  float identical_row_probability = 0.3f;  // a run of identical houses at a fixed spacing
  float open_field_probability = 0.15f;    // a stretch of street with no buildings

  // Vegetation and street furniture.
  float tree_row_probability = 0.5f;  // evenly spaced trees along a stretch of street
  float tree_spacing = 9.0f;
  float tree_height_min = 5.0f, tree_height_max = 11.0f;
  float conifer_probability = 0.2f;
  float hedge_probability = 0.3f;
  float parked_car_probability = 0.35f;
  float pole_spacing = 30.0f;

  // How the satellite image differs from the ground view.
  float sat_sun_azimuth = 2.3f, sat_sun_elevation = 0.9f;  // rad
  float ground_sun_azimuth = 1.0f, ground_sun_elevation = 0.8f;
  Eigen::Vector3f sat_gain = Eigen::Vector3f::Ones(), sat_bias = Eigen::Vector3f::Zero();
  float sat_blur_px = 0.7f;
  int sat_jpeg_quality = 75;
  float sat_shift_m = 0.3f;  // misregistration
  float sat_rotation_deg = 0.1f;
};

WorldStyle drawWorldStyle(std::uint64_t area_seed);

}  // namespace pidloc::sim
