#pragma once
// What `pidloc run` reports about a run besides the trajectories: the gaps (runs of frames
// that lost a scan, an image or the satellite map), the fixes and the per-stage timings, as the
// JSON objects metrics.json holds, and the fixes as CSV.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pidloc/pipeline/fusion_frame.h"

namespace pidloc {

// Consecutive frames with the same gap kind become one entry {kind, first_frame, last_frame,
// frames}; for fix gaps (image, map, view) "consecutive" means consecutive fix attempts.
nlohmann::json gapsToJson(const std::vector<FusionFrame>& frames);
// {attempted, accepted, rejected_by_gate, skipped}.
nlohmann::json fixesToJson(const std::vector<FusionFrame>& frames);
// Every measurement the window was given, whatever its source: per stream (UnaryDecision::stream)
// {given, accepted, rejected_by_gate, not_keyframe}.
nlohmann::json measurementsToJson(const std::vector<FusionFrame>& frames);
// {odometry, pidloc (the tracker's fixes), search (relocalization searches), backend: {median,
// mean, max} in ms over the frames that ran the stage}, longest_pidloc_stall_ms (a fix or a
// search, whichever took longest), frames_per_second = frames / wall_seconds.
nlohmann::json timingsToJson(const std::vector<FusionFrame>& frames, double wall_seconds);
// {readings, accepted, rejected_by_gate, discarded (|g| off), magnitude_m_s2 statistics}; with
// `truth` also the angle to the true up direction (median, mean, max, count), in degrees, of the
// accepted readings (tilt_error_deg) and of those the gate rejected (rejected_tilt_error_deg).
nlohmann::json gravityToJson(const std::vector<FusionFrame>& frames,
                             const std::vector<Pose3>* truth);
// The odometry against the accelerometers (odometry_check.h): {checked, rejected, rejected_frames
// [{frame, nis, odometry_speed_m_s, accelerometer_speed_m_s}], nis statistics}; with `truth`
// also, over the rejected frames, the translation error (m) of the odometry's motion and of the
// motion used instead (odometry_error_m, used_error_m statistics).
nlohmann::json odometryCheckToJson(const std::vector<FusionFrame>& frames,
                                   const std::vector<Pose3>* truth);
// Whether the fixes refine the prediction they start from (frontend/pidloc/refinement.h): every
// measured fix against its prediction, both against `truth` (vehicle poses in the map frame).
nlohmann::json fixRefinementToJson(const std::vector<FusionFrame>& frames,
                                   const std::vector<Pose3>& truth);
// How correlated successive fix errors are, the reason fixes treated as independent let their
// common bias through (PIDLOC_NOTES). For errors e_k of consecutive measured fixes (x-y, metres),
//   rho(l) = sum_k e_k . e_{k+l} / sum_k |e_k|^2      (about zero, not the mean: a shared bias
//                                                      is the correlation that matters),
// and the integrated correlation time tau = 1 + 2 sum_{l=1..L} rho(l), summed while rho stays
// positive (L <= max_lag): N such fixes carry the information of N / tau independent ones, so
// tau is the factor by which their covariance would have to grow to be honest about a bias.
struct ErrorCorrelation {
  std::vector<double> rho;  // lags 1..max_lag (fewer for short sequences)
  double integrated_time = 1.0;
};
ErrorCorrelation errorCorrelation(const std::vector<Eigen::Vector2d>& errors, int max_lag);
// {"lag_fixes", "rho", "integrated_time", "fixes"} for the measured fixes against `truth`.
nlohmann::json fixErrorCorrelationToJson(const std::vector<FusionFrame>& frames,
                                         const std::vector<Pose3>& truth, int max_lag = 20);

// Losses of lock and relocalizations (pipeline/relocalization.h): {enabled, searches,
// searches_along_observed (those whose probes placed the car along the road), frames_lost, losses:
// [{frame, distance_m, reason, error_m}], recoveries: [{frame, distance_m, reason, lost_for_m,
// searches, error_m}], grid_overrules: [{frame, distance_m, mass, error_before_m, grid_error_m}],
// reanchors: [{frame, distance_m, reason, error_before_m, error_m}] (fixes that failed the gate
// but agreed moved the window; lock kept)}: distance_m is travelled from the start (by the truth),
// error_m the online estimate's horizontal error against `truth` after the frame, error_before_m
// the prediction's before it.
nlohmann::json relocalizationToJson(const std::vector<FusionFrame>& frames,
                                    const std::vector<Pose3>& truth,
                                    const RelocalizationConfig& config);
// Whether the online estimate's covariance is honest: for every frame the normalized estimation
// error squared of (x, y, yaw) against `truth`, e^T P^-1 e with P the x, y, yaw block of the
// online covariance (chi-square with 3 degrees of freedom when honest: mean 3, 95 % below 7.81).
// {frames, nees_mean, nees_median, coverage_95}, and each axis alone in the true heading's frame
// (nees_along_mean, nees_across_mean, nees_yaw_mean: e_i^2 / P_ii, mean 1 when honest).
nlohmann::json onlineConsistencyToJson(const std::vector<FusionFrame>& frames,
                                       const std::vector<Pose3>& truth);

// Whether the odometry's covariance is honest over distance: over non-overlapping stretches of
// 1, 10 and 100 frames, the odometry's motion and its covariance chained along the stretch
// (compose(), pose_propagation.h) against the true motion; the mean and median translational
// NEES (3 degrees of freedom: 3 and 2.37 when honest) per stretch length, and the rotation's
// mean NEES (rotation_nees_mean, 3 degrees of freedom as well) and that of the rotation about
// the vehicle's up axis alone (yaw_nees_mean, 1 degree of freedom). Odometry errors are
// correlated, so a covariance honest frame to frame can be over-confident over 100 frames.
nlohmann::json odometryConsistencyToJson(const std::vector<FusionFrame>& frames,
                                         const std::vector<Pose3>& truth);
// One line per relocalization search: frame, time, start (the window's prediction), what it
// found (the probes' consensus: pose, whether the probes placed the car along the road, how many
// agreed, their spread along it), each of up to `probes` probes' last pass (probe1_x, ...; empty
// when a probe ended before its `passes` passes), the window's decision and the frame's gap; with
// `truth` the start's and the found pose's errors, also along and across the true heading.
std::string searchesCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth,
                        int probes, int passes);

// One line per frame: the online (causal) estimate and its 1-sigma in x, y (map frame) and yaw;
// with `truth` also its error along and across the true heading, in yaw, and its x-y-yaw NEES.
std::string onlineCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth);

// One line per fix attempt: frame, time, predicted, measured and its sigmas, decision, gate
// statistic, gap; with `truth` (vehicle poses in the map frame) also the errors of both.
std::string fixesCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth);

// {attempted, no_data (outside the DEM or over a hole), accepted, rejected_by_gate}; with
// `truth` also residual_m: the true pose's height above the DEM plane less body_height, over
// the accepted ones (median, mean, max of |r|, and rmse) -- the factor's real error.
nlohmann::json heightToJson(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth,
                            double body_height);
// One line per gravity reading: frame, time, the measured up direction, its magnitude and what
// became of it (accepted, rejected_by_gate, discarded for its magnitude, not_keyframe); with
// `truth` also its angle to the true up direction and that of the smoother's estimate after it.
std::string gravityCsv(const std::vector<FusionFrame>& frames, const std::vector<Pose3>* truth);

}  // namespace pidloc
