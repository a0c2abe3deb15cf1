// pidloc's AbsolutePoseFactor inside a GTSAM graph (built only where GTSAM is installed).
//
// GTSAM's Pose3 tangent is (omega, v): rotation first, then translation, with translation
// perturbed in the body frame: T Exp([w; v]) ~ (R Exp(w), t + R v). pidloc's is (d_p, d_theta)
// with d_p in the map frame: (R Exp(d_theta), t + d_p). So d_p = R v, d_theta = w, and
//   H_gtsam = H_pidloc * [0 R; I 0]   (6x6, columns (w, v) of GTSAM).
// GTSAM whitens with the noise model itself, so we hand it the unwhitened error.

#include <gtsam/geometry/Pose3.h>
#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/Values.h>
#include <gtsam/slam/BetweenFactor.h>
#include <gtsam/slam/PriorFactor.h>

#include <iostream>

#include "factors/absolute_pose_factor.h"

namespace {

class GtsamAbsolutePoseFactor : public gtsam::NoiseModelFactor1<gtsam::Pose3> {
 public:
  GtsamAbsolutePoseFactor(gtsam::Key key, const pidloc::Pose2& measured,
                          const Eigen::Matrix3d& covariance)
      : gtsam::NoiseModelFactor1<gtsam::Pose3>(gtsam::noiseModel::Gaussian::Covariance(covariance),
                                               key),
        factor_(measured, covariance) {}

  gtsam::Vector evaluateError(const gtsam::Pose3& x,
                              boost::optional<gtsam::Matrix&> H = boost::none) const override {
    pidloc::Pose3 pose = pidloc::Pose3::Identity();
    pose.linear() = x.rotation().matrix();
    pose.translation() = x.translation();
    pidloc::AbsolutePoseFactor::Jacobian h;
    const Eigen::Vector3d e = factor_.error(pose, H ? &h : nullptr);
    if (H) {
      Eigen::Matrix<double, 6, 6> to_pidloc = Eigen::Matrix<double, 6, 6>::Zero();
      to_pidloc.block<3, 3>(0, 3) = pose.linear();                // d_p = R v
      to_pidloc.block<3, 3>(3, 0) = Eigen::Matrix3d::Identity();  // d_theta = w
      *H = h * to_pidloc;
    }
    return e;
  }

 private:
  pidloc::AbsolutePoseFactor factor_;
};

}  // namespace

int main() {
  using gtsam::symbol_shorthand::X;
  gtsam::NonlinearFactorGraph graph;
  const auto odometry_noise = gtsam::noiseModel::Diagonal::Sigmas(
      (gtsam::Vector6() << 0.01, 0.01, 0.01, 0.1, 0.1, 0.1).finished());
  graph.addPrior(X(0), gtsam::Pose3(), odometry_noise);
  graph.emplace_shared<gtsam::BetweenFactor<gtsam::Pose3>>(
      X(0), X(1), gtsam::Pose3(gtsam::Rot3(), gtsam::Point3(10, 0, 0)), odometry_noise);
  graph.emplace_shared<GtsamAbsolutePoseFactor>(X(1), pidloc::Pose2{10.5, 0.3, 0.02},
                                                Eigen::Vector3d(2.25, 2.25, 7e-4).asDiagonal());
  gtsam::Values initial;
  initial.insert(X(0), gtsam::Pose3());
  initial.insert(X(1), gtsam::Pose3(gtsam::Rot3(), gtsam::Point3(9, 1, 0)));
  const gtsam::Values result = gtsam::LevenbergMarquardtOptimizer(graph, initial).optimize();
  result.at<gtsam::Pose3>(X(1)).print("x1 ");
  std::cout << std::endl;
  return 0;
}
