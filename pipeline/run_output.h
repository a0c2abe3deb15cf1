#pragma once
// What `pidloc run` writes of a finished run into its folder (apps/run.cpp lists the files):
// the four trajectories in KITTI and TUM form, the per-fix, per-frame, per-reading and
// per-search CSVs, metrics.json (run_report.h's objects), the drive's pose graph as g2o, and the
// plots over the satellite map and over distance.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pidloc/backend/pose_graph.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/pipeline/fusion_config.h"
#include "pidloc/pipeline/fusion_frame.h"

namespace pidloc {

struct FinishedRun {
  std::filesystem::path sequence, map, dem, model;  // dem empty: the run had none
  // How each raster became the map frame (SatelliteMap/ElevationMap::provenance) and what the
  // DEM's heights were taken as (ElevationMap::heightReference).
  std::string map_provenance, dem_provenance, dem_heights;
  std::string drive_name;  // for the plots' titles
  FusionConfig config;
  std::vector<FusionFrame> frames;
  std::vector<double> stamps;  // one per frame (at least)
  std::vector<Pose3> truth;    // vehicle poses in the map frame, one per frame
  std::vector<Pose3> fused;    // the smoothed trajectory (CrossViewFusion::smoothedTrajectory)
  PoseGraph drive_graph;       // the smoother's driveGraph()
  double wall_seconds = 0.0;
  // The process's resident memory (frame, MiB) as the run went, and its peak.
  std::vector<std::pair<std::size_t, double>> resident_mb;
  std::optional<double> peak_resident_mb;
  bool complete = true;  // false when the run stopped before the drive's (or --max-frames') end
};

// Writes every file of `run` into `folder` (which exists: the staging folder) and returns the
// summary the program prints once the folder is in place at `destination`.
std::string writeRunFolder(const FinishedRun& run, const SatelliteMap& map,
                           const std::filesystem::path& folder,
                           const std::filesystem::path& destination);

}  // namespace pidloc
