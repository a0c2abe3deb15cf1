#pragma once
// Whether a localizer refines the pose it starts from, or echoes it. For every estimate, compare
// its x-y error with the x-y error of the pose it started from (the perturbed start in a
// single-frame test, the smoother's prediction in `pidloc run`):
//  - the slope of the final error on the starting error, by ordinary least squares over the x and
//    y components pooled: 0 for an independent measurement, 1 for an output that keeps its
//    input's error (PIDLOC_NOTES: "a measurement that refines");
//  - their correlation;
//  - the fraction of estimates closer to the truth than their start, overall and per bin of
//    starting error (0-1, 1-2, 2-5, 5-10 m by default), with both medians per bin.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace pidloc {

struct RefinementSample {
  Eigen::Vector2d start_error = Eigen::Vector2d::Zero();        // start - truth, metres (map axes)
  Eigen::Vector2d final_error = Eigen::Vector2d::Zero();        // estimate - truth
  double start_yaw_deg = 0.0, final_yaw_deg = 0.0;              // absolute, wrapped to [0, 180]
  double start_yaw_error_deg = 0.0, final_yaw_error_deg = 0.0;  // signed, in [-180, 180)
};

struct RefinementBin {
  double from_m = 0.0, to_m = 0.0;  // starting position error in [from, to)
  std::size_t samples = 0;
  double start_median_m = 0.0, final_median_m = 0.0, improved_fraction = 0.0;
};

struct Refinement {
  std::size_t samples = 0;
  double start_median_m = 0.0, final_median_m = 0.0;
  double start_yaw_median_deg = 0.0, final_yaw_median_deg = 0.0;
  double slope = 0.0, correlation = 0.0;    // final error on starting error (0 when undefined)
  double improved_fraction = 0.0;           // final closer to the truth than the start
  double improved_fraction_above_1m = 0.0;  // among starts more than 1 m off
  std::vector<RefinementBin> bins;
};

// `edges` are the bin limits in metres (increasing); starts outside them count in the totals.
Refinement refinement(const std::vector<RefinementSample>& samples,
                      const std::vector<double>& edges = {0.0, 1.0, 2.0, 5.0, 10.0});

// {"samples", "start_median_m", "final_median_m", "start_yaw_median_deg", "final_yaw_median_deg",
//  "slope", "correlation", "improved_fraction", "improved_fraction_above_1m",
//  "bins": [{"from_m", "to_m", "samples", "start_median_m", "final_median_m",
//            "improved_fraction"}]} as a JSON text.
std::string refinementJson(const Refinement& r);

}  // namespace pidloc
