// The sliding-window examples of docs/factors.md and backend/sliding_window_smoother.h, compiled
// as they are printed there (docs_test.cpp checks the printed copies against the marked
// regions), and run.
#include <gtest/gtest.h>

// [doc:docs/factors.md:sliding_window]
#include <pidloc/backend/sliding_window_smoother.h>

// A measurement pidloc does not have: the map-frame easting alone. e = p_x - reading, and in
// pidloc's tangent x [+] d = (p + d_p, R Exp(d_theta)) its Jacobian is H = [1 0 0 0 0 0].
class MyFactor final : public pidloc::UnaryPoseFactor<MyFactor, 1> {
 public:
  MyFactor(double reading, double sigma, const pidloc::MEstimator& loss)
      : UnaryPoseFactor(
            pidloc::RobustNoise<1>(pidloc::GaussianNoise<1>::fromSigmas(Error(sigma)), loss)),
        reading_(reading) {}
  Error error(const pidloc::Pose3& x, Jacobian* H = nullptr) const {
    if (H) *H = Jacobian::Unit(0);
    return Error(x.translation().x() - reading_);
  }

 private:
  double reading_;
};

// Pose k joins the window at predicted_pose, through the odometry from pose k - 1 (T_{k-1}^-1 T_k,
// RelativePoseFactor's covariance), with a reading of MyFactor's on it.
pidloc::UpdateResult addPose(pidloc::SlidingWindowSmoother& window, pidloc::Key k,
                             const pidloc::Pose3& predicted_pose, const pidloc::Pose3& odometry,
                             const pidloc::Matrix6d& odometry_covariance, double reading,
                             double sigma) {
  pidloc::NewFactors factors;
  factors.addRelative(k - 1, k, odometry, odometry_covariance);
  factors.addUnary(k, std::make_unique<MyFactor>(reading, sigma, pidloc::MEstimator::huber()),
                   pidloc::GatePolicy{"my_sensor", 0.999, 3});  // stream, confidence, streak
  const pidloc::UpdateResult result = window.update(std::move(factors), {{k, predicted_pose}});
  // result.unaries[i]: each measurement's gate decision and Mahalanobis distance
  return result;
}
// [/doc:docs/factors.md:sliding_window]

namespace pidloc {

// The update of sliding_window_smoother.h's opening comment.
UpdateResult updateWindow(SlidingWindowSmoother& window, NewFactors factors,
                          const NewValues& values, const KeyTimestamps& timestamps) {
  // [doc:backend/sliding_window_smoother.h]
  const UpdateResult result = window.update(std::move(factors), values, timestamps);
  // [/doc:backend/sliding_window_smoother.h]
  return result;
}

namespace {

const Matrix6d kOdometryCovariance =
    (Vector6d() << 1e-2, 1e-2, 1e-2, 1e-6, 1e-6, 1e-6).finished().asDiagonal();

SlidingWindowSmoother started() {
  SlidingWindowSmoother window;
  NewFactors first;
  first.addUnary(0, std::make_unique<PriorFactor>(Pose3::Identity(), Matrix6d::Identity() * 1e-6));
  updateWindow(window, std::move(first), {{0, Pose3::Identity()}}, {{0, 0.0}});
  return window;
}

// 0.1 m sigma on each: a reading 0.1 m east of the odometry's pose passes the gate and meets it
// halfway; one 5 m east is some 30 sigma out and stays out.
TEST(DocsExamples, TheSlidingWindowExampleGatesAndFusesItsOwnFactor) {
  SlidingWindowSmoother window = started();
  const Pose3 odometry = toPose3({1.0, 0.0, 0.0});
  const UpdateResult near = addPose(window, 1, odometry, odometry, kOdometryCovariance, 1.1, 0.1);
  ASSERT_EQ(near.unaries.size(), 1u);
  EXPECT_EQ(near.unaries[0].stream, "my_sensor");
  EXPECT_EQ(near.unaries[0].decision, GateDecision::kAccepted);
  EXPECT_NEAR(near.unaries[0].mahalanobis_squared, 0.1 * 0.1 / 0.02, 1e-3);
  EXPECT_NEAR(window.estimate(1).translation().x(), 1.05, 1e-3);

  const Pose3 predicted = window.estimate(1) * odometry;
  const UpdateResult far = addPose(window, 2, predicted, odometry, kOdometryCovariance, 7.0, 0.1);
  EXPECT_EQ(far.unaries[0].decision, GateDecision::kRejectedByGate);
  EXPECT_NEAR(window.estimate(2).translation().x(), predicted.translation().x(), 1e-6);
}

TEST(DocsExamples, TheSmoothersUpdateExampleAddsPosesAndTheirTimestamps) {
  WindowConfig config;
  config.lag_s = 1.5;
  SlidingWindowSmoother window(config);
  NewFactors first;
  first.addUnary(0, std::make_unique<PriorFactor>(Pose3::Identity(), Matrix6d::Identity() * 1e-6));
  updateWindow(window, std::move(first), {{0, Pose3::Identity()}}, {{0, 0.0}});
  for (Key k = 1; k <= 3; ++k) {
    NewFactors factors;
    factors.addRelative(k - 1, k, toPose3({1.0, 0.0, 0.0}), kOdometryCovariance);
    updateWindow(window, std::move(factors), {{k, toPose3({double(k), 0.0, 0.0})}},
                 {{k, double(k)}});
  }
  EXPECT_EQ(window.windowKeys(), (std::vector<Key>{2, 3}));  // none older than 1.5 s
  EXPECT_NEAR(window.estimate(3).translation().x(), 3.0, 1e-6);
}

}  // namespace
}  // namespace pidloc
