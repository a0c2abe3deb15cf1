#include "pidloc/sim/world_style.h"

#include <random>

namespace pidloc::sim {
namespace {
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  float uniform(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng_); }
  Eigen::Vector3f colour(const Eigen::Vector3f& base, float spread) {
    Eigen::Vector3f c;
    for (int i = 0; i < 3; ++i) c[i] = std::clamp(base[i] + uniform(-spread, spread), 0.02f, 0.98f);
    return c;
  }
  // A palette of `n` colours around one of the area's `bases`.
  std::vector<Eigen::Vector3f> palette(const std::vector<Eigen::Vector3f>& bases, int n,
                                       float spread) {
    std::vector<Eigen::Vector3f> out;
    for (int i = 0; i < n; ++i) {
      out.push_back(colour(
          bases[std::uniform_int_distribution<std::size_t>(0, bases.size() - 1)(rng_)], spread));
    }
    return out;
  }

 private:
  std::mt19937_64 rng_;
};
}  // namespace

WorldStyle drawWorldStyle(std::uint64_t area_seed) {
  Draw d(area_seed * 7919 + 17);
  WorldStyle s;
  const float grey = d.uniform(0.18f, 0.34f);
  s.asphalt = d.colour({grey, grey, grey * 1.05f}, 0.03f);
  s.marking = d.colour({0.92f, 0.92f, 0.88f}, 0.05f);
  s.sidewalk = d.colour({0.55f, 0.52f, 0.48f}, 0.12f);
  s.kerb = d.colour({0.62f, 0.62f, 0.6f}, 0.06f);
  s.grass = d.colour({0.22f, 0.42f, 0.16f}, 0.08f);
  s.field = d.colour({0.55f, 0.5f, 0.25f}, 0.12f);
  s.soil = d.colour({0.42f, 0.33f, 0.22f}, 0.06f);
  s.trunk = d.colour({0.3f, 0.22f, 0.15f}, 0.04f);
  s.foliage = d.colour({0.16f, 0.36f, 0.12f}, 0.08f);
  s.conifer = d.colour({0.08f, 0.24f, 0.1f}, 0.04f);
  s.hedge = d.colour({0.12f, 0.3f, 0.1f}, 0.05f);
  // Each area keeps two or three facade and roof families, as city districts do.
  s.facades =
      d.palette({d.colour({0.8f, 0.75f, 0.65f}, 0.15f), d.colour({0.6f, 0.45f, 0.35f}, 0.15f),
                 d.colour({0.75f, 0.78f, 0.8f}, 0.1f)},
                6, 0.06f);
  s.roofs = d.palette({d.colour({0.55f, 0.2f, 0.12f}, 0.1f), d.colour({0.3f, 0.3f, 0.32f}, 0.08f),
                       d.colour({0.5f, 0.48f, 0.45f}, 0.1f)},
                      5, 0.05f);
  s.cars = d.palette({{0.8f, 0.8f, 0.82f},
                      {0.1f, 0.1f, 0.12f},
                      {0.5f, 0.1f, 0.1f},
                      {0.15f, 0.2f, 0.45f},
                      {0.45f, 0.45f, 0.45f}},
                     8, 0.05f);

  s.lane_width = d.uniform(3.0f, 3.8f);
  s.parking_width = d.uniform(0.0f, 1.0f) < 0.6f ? d.uniform(1.8f, 2.4f) : 0.3f;
  s.sidewalk_width = d.uniform(1.5f, 3.5f);
  s.dash_length = d.uniform(2.5f, 4.0f);
  s.dash_gap = s.dash_length * d.uniform(1.5f, 3.0f);
  s.texture_contrast = d.uniform(0.08f, 0.25f);

  s.building_frontage = d.uniform(0.45f, 0.95f);
  s.setback_min = d.uniform(0.5f, 3.0f);
  s.setback_max = s.setback_min + d.uniform(1.0f, 8.0f);
  s.length_min = d.uniform(6.0f, 12.0f);
  s.length_max = s.length_min + d.uniform(4.0f, 25.0f);
  s.depth_min = d.uniform(6.0f, 10.0f);
  s.depth_max = s.depth_min + d.uniform(2.0f, 10.0f);
  s.height_min = d.uniform(4.0f, 8.0f);
  s.height_max = s.height_min + d.uniform(3.0f, 20.0f);
  s.gable_probability = d.uniform(0.0f, 0.8f);
  s.window_spacing = d.uniform(2.2f, 4.0f);
  s.identical_row_probability = d.uniform(0.15f, 0.6f);
  s.open_field_probability = d.uniform(0.05f, 0.3f);

  s.tree_row_probability = d.uniform(0.2f, 0.8f);
  s.tree_spacing = d.uniform(6.0f, 14.0f);
  s.tree_height_min = d.uniform(4.0f, 7.0f);
  s.tree_height_max = s.tree_height_min + d.uniform(2.0f, 8.0f);
  s.conifer_probability = d.uniform(0.0f, 0.5f);
  s.hedge_probability = d.uniform(0.1f, 0.6f);
  s.parked_car_probability = s.parking_width > 1.0f ? d.uniform(0.2f, 0.7f) : 0.0f;
  s.pole_spacing = d.uniform(20.0f, 45.0f);

  s.sat_sun_azimuth = d.uniform(0.0f, 6.2831853f);
  s.sat_sun_elevation = d.uniform(0.6f, 1.2f);
  s.ground_sun_azimuth = d.uniform(0.0f, 6.2831853f);
  s.ground_sun_elevation = d.uniform(0.5f, 1.1f);
  for (int i = 0; i < 3; ++i) {
    s.sat_gain[i] = d.uniform(0.8f, 1.15f);
    s.sat_bias[i] = d.uniform(-0.05f, 0.06f);
  }
  s.sat_blur_px = d.uniform(0.4f, 1.1f);
  s.sat_jpeg_quality = static_cast<int>(d.uniform(55.0f, 90.0f));
  s.sat_shift_m = d.uniform(0.1f, 0.5f);
  s.sat_rotation_deg = d.uniform(-0.2f, 0.2f);
  return s;
}

}  // namespace pidloc::sim
