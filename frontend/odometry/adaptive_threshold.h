#pragma once
// KISS-ICP's adaptive correspondence threshold. How far a correct correspondence can be from
// its map point is set by how wrong the initial guess usually is: the constant-velocity
// prediction's deviation from the ICP result, accumulated over the drive, becomes sigma, and
// registration gates at 3 sigma with a kernel of sigma / 3.

#include "pidloc/geometry/pose.h"

namespace pidloc::odometry {

class AdaptiveThreshold {
 public:
  AdaptiveThreshold(double initial_threshold, double min_motion, double max_range);

  // sqrt of the mean squared model error; `initial_threshold` until the first sample.
  double sigma() const;
  // `deviation` = prediction^-1 * estimate. Deviations below `min_motion` are left out: the
  // near-perfect predictions of a parked car would shrink sigma until the next manoeuvre fell
  // outside the gate.
  void update(const Pose3& deviation);
  // The deviation as the largest displacement it causes on a point at max_range: translation
  // plus the chord 2 r sin(theta / 2) swept by the rotation.
  double modelError(const Pose3& deviation) const;

 private:
  double min_motion_, max_range_;
  double sum_squared_error_;
  int samples_;
};

}  // namespace pidloc::odometry
