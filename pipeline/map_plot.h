#pragma once
// The bird's-eye picture of a run: trajectories drawn over the satellite map they were
// localized in, cropped to the drive (plus a margin) and scaled to at most `max_side` pixels,
// with a scale bar and a legend. Written atomically as PNG.

#include <filesystem>
#include <string>
#include <vector>

#include "pidloc/geometry/pose.h"
#include "pidloc/io/satellite_map.h"

namespace pidloc {

struct MapTrack {
  std::string label;
  std::vector<Eigen::Vector2d> points;  // map frame (east, north), metres
  cv::Scalar color{255, 255, 255};      // BGR
  int thickness = 2;
};

struct MapMarkers {
  std::string label;
  std::vector<Eigen::Vector2d> points;
  cv::Scalar color{0, 255, 255};
};

// Throws std::invalid_argument when no track has a point. Parts of the crop outside the map
// are drawn grey.
void writeTrajectoriesOverMap(const std::filesystem::path& path, const SatelliteMap& map,
                              const std::vector<MapTrack>& tracks,
                              const std::vector<MapMarkers>& markers, const std::string& title,
                              int max_side = 1600, double margin_m = 40.0);

}  // namespace pidloc
