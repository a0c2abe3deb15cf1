#pragma once
// Shared helpers for the factor tests: random poses and central-difference Jacobians in
// pidloc's tangent (x [+] d = (p + d_p, R Exp(d_theta))).

#include <Eigen/Core>
#include <functional>
#include <random>

#include "pidloc/geometry/lie.h"

namespace pidloc::testing {

inline Pose3 randomPose(std::mt19937& rng, double translation_scale = 10.0) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi(i) = n(rng);
  xi.head<3>() *= translation_scale;
  return retract(Pose3::Identity(), xi);
}

// d f(x [+] d) / d d at d = 0, by central differences.
inline Eigen::MatrixXd numericJacobian(const std::function<Eigen::VectorXd(const Pose3&)>& f,
                                       const Pose3& x, double step = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd j(f0.size(), 6);
  for (int i = 0; i < 6; ++i) {
    Vector6d d = Vector6d::Zero();
    d(i) = step;
    j.col(i) = (f(retract(x, d)) - f(retract(x, -d))) / (2.0 * step);
  }
  return j;
}

}  // namespace pidloc::testing
