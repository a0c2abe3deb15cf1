#pragma once
// The ground of the synthetic world: a road laid along the drive, with lanes, markings, kerbs and
// sidewalks, and lots of grass, soil and fields beyond; as rasters in the map frame (material,
// albedo, distance to the road) and a terrain height field that follows the drive's real heights.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>

#include "pidloc/sim/drive_path.h"
#include "pidloc/sim/materials.h"
#include "pidloc/sim/ray_scene.h"
#include "pidloc/sim/world_style.h"

namespace pidloc::sim {

struct GroundMapConfig {
  double resolution = 0.1;   // metres per ground-raster pixel
  double margin = 60.0;      // world extends this far beyond the drive
  double height_cell = 2.0;  // terrain mesh spacing, metres
};

class GroundMap {
 public:
  GroundMap(const DrivePath& path, const WorldStyle& style, std::uint64_t layout_seed,
            const GroundMapConfig& config = {});

  // Material and colour of the ground at p. Computed from the (bilinearly interpolated) distance
  // and arc length along the road, so marking edges stay sharp at any viewing distance.
  void surfaceAt(const Eigen::Vector2f& p, Material* material, Eigen::Vector3f* albedo) const;
  Material materialAt(const Eigen::Vector2f& p) const;
  float heightAt(const Eigen::Vector2f& p) const;  // bilinear on the terrain grid
  // Distance to the nearest road centreline, metres (large outside the raster).
  float roadDistance(const Eigen::Vector2f& p) const;

  // The road's cross-section, distances from the centreline.
  float laneEdge() const { return style_.lane_width; }
  float roadEdge() const { return style_.lane_width + style_.parking_width; }
  float kerbEdge() const { return roadEdge() + 0.25f; }
  float sidewalkEdge() const { return kerbEdge() + style_.sidewalk_width; }

  Eigen::Vector2d minCorner() const { return min_corner_; }
  Eigen::Vector2d maxCorner() const { return max_corner_; }
  void addTerrain(MeshBuilder* mesh) const;

 private:
  // Bilinear sample of a CV_32F raster at p; false outside.
  bool sample(const cv::Mat& raster, const Eigen::Vector2f& p, float* value) const;

  WorldStyle style_;
  GroundMapConfig config_;
  Eigen::Vector2d min_corner_, max_corner_;  // map frame; raster row 0 is at max_corner_.y()
  std::uint64_t noise_seed_ = 0;
  cv::Mat distance_;  // CV_32F, metres to the road centreline
  cv::Mat arc_;       // CV_32F, arc length along the road at the nearest centreline point
  cv::Mat height_;    // CV_32F terrain heights on the height_cell grid
};

}  // namespace pidloc::sim
