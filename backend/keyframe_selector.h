#pragma once
// KeyframeSelector: which frames of a frame-rate front end become poses of the window. A frame
// becomes a keyframe when the motion since the last keyframe exceeds a distance or an angle, or
// when the caller says it must (it carries a measurement). Odometry between keyframes is chained
// with its covariance (pose_propagation.h) into the one relative factor the window gets.
//
// Split in a const query and a commit, so that a caller can validate everything before it
// changes anything.

#include "pidloc/backend/pose_propagation.h"

namespace pidloc {

class KeyframeSelector {
 public:
  // Throws std::invalid_argument for a negative or non-finite threshold.
  KeyframeSelector(double distance_m, double angle_deg);

  // The motion since the last keyframe with this frame's odometry appended.
  PoseWithCovariance extended(const Pose3& odometry, const Matrix6d& covariance) const;
  bool farEnough(const PoseWithCovariance& since_keyframe) const;
  // Commits a frame: a keyframe starts the chain again, any other frame extends it.
  void commit(const PoseWithCovariance& since_keyframe, bool keyframe);

  // The motion (and its covariance) from the last keyframe to the last frame.
  const PoseWithCovariance& sinceKeyframe() const { return since_keyframe_; }

 private:
  double distance_m_;
  double angle_rad_;
  PoseWithCovariance since_keyframe_;
};

}  // namespace pidloc
