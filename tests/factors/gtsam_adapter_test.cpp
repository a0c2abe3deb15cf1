// The GTSAM adapter (gtsam/absolute_pose_factor.h) inside GTSAM, built wherever GTSAM is found:
// its Jacobian against GTSAM's own numerical derivative, and a small graph solved with it.
#include <gtest/gtest.h>
#include <gtsam/base/numericalDerivative.h>
#include <gtsam/inference/Symbol.h>
#include <gtsam/nonlinear/LevenbergMarquardtOptimizer.h>
#include <gtsam/nonlinear/NonlinearFactorGraph.h>
#include <gtsam/nonlinear/Values.h>
#include <gtsam/slam/BetweenFactor.h>

#include "pidloc/gtsam/absolute_pose_factor.h"

namespace pidloc {
namespace {
using gtsam::symbol_shorthand::X;

TEST(GtsamAdapter, JacobianMatchesGtsamsNumericalDerivative) {
  const gtsam::Pose3 x(gtsam::Rot3::RzRyRx(0.05, -0.03, 1.2), gtsam::Point3(10.0, -4.0, 1.0));
  const GtsamAbsolutePoseFactor factor(X(0), Pose2{10.5, -3.0, 1.1},
                                       Eigen::Vector3d(1.0, 1.0, 0.01).asDiagonal());
  gtsam::Matrix H;
  factor.evaluateError(x, H);
  const std::function<gtsam::Vector(const gtsam::Pose3&)> error = [&](const gtsam::Pose3& p) {
    return factor.evaluateError(p);
  };
  const gtsam::Matrix numeric =
      gtsam::numericalDerivative11<gtsam::Vector, gtsam::Pose3>(error, x, 1e-6);
  EXPECT_LT((H - numeric).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(GtsamAdapter, AFixAndTheOdometryMeetWhereTheirWeightsSay) {
  // X(0) held at the origin; the odometry says X(1) is 10 m ahead (0.5 m sigma), the fix that it
  // is 0.8 m to the left of that (0.1 m sigma): the least-squares y is 0.8 * 0.25 / 0.26.
  gtsam::NonlinearFactorGraph graph;
  graph.addPrior(X(0), gtsam::Pose3(), gtsam::noiseModel::Isotropic::Sigma(6, 1e-4));
  graph.emplace_shared<gtsam::BetweenFactor<gtsam::Pose3>>(
      X(0), X(1), gtsam::Pose3(gtsam::Rot3(), gtsam::Point3(10, 0, 0)),
      gtsam::noiseModel::Diagonal::Sigmas(
          (gtsam::Vector6() << 0.01, 0.01, 0.01, 0.5, 0.5, 0.5).finished()));
  graph.emplace_shared<GtsamAbsolutePoseFactor>(X(1), Pose2{10.0, 0.8, 0.0},
                                                Eigen::Vector3d(0.01, 0.01, 1e-4).asDiagonal());
  gtsam::Values initial;
  initial.insert(X(0), gtsam::Pose3());
  initial.insert(X(1), gtsam::Pose3(gtsam::Rot3(), gtsam::Point3(9, 1, 0)));
  const gtsam::Values result = gtsam::LevenbergMarquardtOptimizer(graph, initial).optimize();
  EXPECT_NEAR(result.at<gtsam::Pose3>(X(1)).translation().y(), 0.8 * 0.25 / 0.26, 0.01);
}

}  // namespace
}  // namespace pidloc
