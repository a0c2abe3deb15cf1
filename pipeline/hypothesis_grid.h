#pragma once
// HypothesisGrid: every place the vehicle may be since lock was lost, weighed by every search
// since then, so that a window the searches keep contradicting can be overruled.
//
// Why. The window takes a search or sets it aside once, when it arrives, against its own doubt
// at that moment, and after ~40 keyframes it marginalizes that choice for good. The wide
// model's searches fail in runs (look-alike places, 17 % of them, about 10 m across the road),
// so a window can take a run of look-alikes while it is wide, become sure of itself, and then
// set aside every good search that would correct it as a look-alike (a kidnapped window that
// took four searches 8-11 m off across the road set aside every good search after them, for
// hundreds of metres). No single search can tell; the searches together can, if each is
// weighed against every hypothesis rather than against the window's one.
//
// The hypotheses. From the first search after the loss, the odometry's own chain of motions is
// a reference trajectory r_t, anchored at the window's prediction a there. The truth is r_t
// moved rigidly, plus the odometry's drift: a hypothesis h = (d, psi) puts the vehicle at
//     p_h(t) = a + d + R(psi) (r_t - a),   heading r_t.yaw + psi,
// with d on a grid of cell_m and psi on one of cell_yaw_deg, as far as extent_sigmas of the
// window's doubt at the loss (at least min_extent, at most max_extent). The prior over h is that
// doubt, a Gaussian.
//
// A search. Its consensus (relocalization.h) says where the car is across the road and nothing
// along it. Its offset across the heading from hypothesis h is
//     nu_h = a_t . (found - p_h(t)),   a_t across the search's start heading,
// and it is weighed with the look-alike mixture the look-alike test uses:
//     L_h = (1 - w) N(nu_h; 0, sigma_c^2 + e^2) + w N(nu_h; 0, sigma_l^2 + e^2),
// e^2 = (drift s)^2 + (cell_m^2 + (s' cell_yaw)^2) / 12: the odometry's drift over the distance s
// travelled since the anchor, and the grid's quantization (s' = |r_t - a|, the lever of the yaw
// cells). Since nu_h is affine in d, each yaw cell is one pass of additions over the x-y cells.
// A look-alike run pulls the posterior towards itself by about ln 90 per search; good searches
// pull it back the same way, so the hypothesis most of the searches agree with wins, however
// late they come.
//
// The verdict (estimate()). The mode's component: the hypotheses whose current position lies
// within component_m of the mode's across the mode's heading and whose yaw is within
// component_yaw_deg; along the road it keeps every cell, so a straight road's doubt along it
// stays in the estimate. Its mass, mean pose and covariance at the current frame.
// SearchSource (search_source.h) overrules the window with it when the mass is at least
// `confidence` after at least `min_searches`, and the window's prediction fails the
// chi-square(3) gate (at overrule_gate_confidence) against it: the window's odometry covariance
// into that frame grows by the grid's prior (the doubt at the loss), so the estimate, a fix with
// the component's covariance, and not the window's past places it.
//
// A mode on the grid's edge (the truth may lie beyond it) never overrules.
//
// Not solved: where the window is wrong along a straight road only, the grid is as unsure there
// as the window, and neither can tell.
// Approximations: the estimate carries the grid's prior and searches the window may have taken
// too, so where it is given as a fix they count twice (the forgetting frees the window from its
// past, not from those); and the drift is per metre travelled, whatever the odometry's own
// covariance said of a frame (a failed frame's constant-velocity guess counts as a good one).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "pidloc/geometry/lie.h"
#include "pidloc/geometry/pose.h"

namespace pidloc {

// The x, y, yaw block of a covariance in lie.h's tangent, symmetrized: x, y and the rotation
// about z, which for a nearly level vehicle is the map's yaw.
Eigen::Matrix3d planarCovariance(const Matrix6d& covariance);
// The (x, y, yaw) error of `estimate` against `reference`, yaw wrapped.
Eigen::Vector3d planarError(const Pose2& estimate, const Pose2& reference);

struct HypothesisGridConfig {
  bool enabled = true;
  double cell_m = 1.0;              // x-y spacing of the hypotheses
  double cell_yaw_deg = 0.5;        // yaw spacing
  double extent_sigmas = 3.0;       // the grid spans this many of the window's sigmas at the loss,
  double min_extent_m = 20.0;       // ... at least this far either way in x and y,
  double max_extent_m = 45.0;       // ... at most this far,
  double min_extent_yaw_deg = 5.0;  // ... and in yaw
  double max_extent_yaw_deg = 15.0;
  double odometry_drift = 0.01;    // the odometry's 1-sigma drift per metre travelled
  double confidence = 0.9;         // the mode's component's mass needed to overrule the window
  int min_searches = 3;            // ... after at least this many searches
  double component_m = 4.0;        // the mode's component: across the mode's heading ...
  double component_yaw_deg = 2.5;  // ... and in yaw
  double overrule_gate_confidence = 0.99;  // the window is overruled when it fails this gate
};

// The mixture each search is weighed with (relocalization.h's look-alike model; these defaults
// are RelocalizationConfig's, fitted by tools/search_error_model.py on the kidnapped calibration
// runs).
struct SearchErrorModel {
  double core_sigma_m = 0.96;
  double lookalike_sigma_m = 9.85;
  double lookalike_weight = 0.17;
};

class HypothesisGrid {
 public:
  static constexpr std::size_t kMaxHypotheses = 20'000'000;  // 80 MB of float
  // At the first search after a loss: the window's prediction `anchor` there, and its (x, y,
  // yaw) covariance, the prior. std::invalid_argument when the cells are not positive or the
  // grid would exceed kMaxHypotheses.
  HypothesisGrid(const HypothesisGridConfig& config, const SearchErrorModel& searches,
                 const Pose2& anchor, const Eigen::Matrix3d& covariance);

  // The odometry's motion since the previous frame, in the vehicle frame (x, y, yaw).
  void addMotion(const Pose2& motion);
  // A search's consensus at the current frame, that started from heading `start_yaw`. A
  // non-finite one is ignored (it would make every hypothesis NaN).
  void addSearch(const Pose2& found, double start_yaw);

  struct Estimate {
    Pose2 pose;                                            // the component's mean, now
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // its (x, y, yaw) covariance
    double mass = 0.0;                                     // its posterior probability
    Pose2 mode;                                            // the most probable hypothesis, now
    // The mode lies on the grid's edge: the truth may be outside it, and `mass` is then only
    // the mass within the grid. SearchSource does not overrule the window on such a verdict.
    bool at_edge = false;
  };
  Estimate estimate() const;

  int searches() const { return searches_; }
  const Eigen::Matrix3d& prior() const { return prior_; }  // (x, y, yaw) at the anchor
  std::size_t size() const { return log_posterior_.size(); }
  // Where hypothesis (d, psi) puts the vehicle now.
  Pose2 poseOf(const Eigen::Vector2d& d, double psi) const;

 private:
  std::size_t index(int ix, int iy, int ik) const {
    return (std::size_t(ik) * ny_ + iy) * nx_ + ix;
  }
  double dx(int ix) const { return (ix - (nx_ - 1) / 2) * config_.cell_m; }
  double dy(int iy) const { return (iy - (ny_ - 1) / 2) * config_.cell_m; }
  double psi(int ik) const;

  HypothesisGridConfig config_;
  SearchErrorModel model_;
  Pose2 anchor_;
  Eigen::Matrix3d prior_;
  Pose2 reference_;         // r_t: the odometry's chain from the anchor
  double travelled_ = 0.0;  // s: its length
  int nx_ = 1, ny_ = 1, nk_ = 1;
  std::vector<float> log_posterior_;  // up to a constant
  int searches_ = 0;
};

}  // namespace pidloc
