#pragma once
// What `pidloc run` reports about a run besides the trajectories: the gaps (runs of frames
// that lost a scan, an image or the satellite map), the fixes and the per-stage timings, as the
// JSON objects metrics.json holds, and the fixes as CSV.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/cross_view_fusion.h"

namespace pidloc {

// Consecutive frames with the same gap kind become one entry {kind, first_frame, last_frame,
// frames}; for fix gaps (image, map, view) "consecutive" means consecutive fix attempts.
nlohmann::json gapsToJson(const std::vector<FusionFrame>& frames);
// {attempted, accepted, rejected_by_gate, skipped}.
nlohmann::json fixesToJson(const std::vector<FusionFrame>& frames);
// {odometry, pidloc, backend: {median, mean, max} in ms over the frames that ran the stage},
// frames_per_second = frames / wall_seconds.
nlohmann::json timingsToJson(const std::vector<FusionFrame>& frames, double wall_seconds);
// One line per fix attempt: frame, time, predicted, measured and its sigmas, decision, gate
// statistic, gap; with `truth` (vehicle poses in the map frame) also the errors of both.
std::string fixesCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth);

}  // namespace pidloc
