// SlidingWindowSmoother's open entry point, update(new factors, new values, timestamps): a
// measurement type of the test's own goes in as one factor, gates are per stream, several poses
// and late measurements in one update, a lag in seconds, and the window against batch solves of
// the same graph (GTSAM's testBatchFixedLagSmoother).
#include "pidloc/backend/sliding_window_smoother.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "pidloc/backend/batch_optimizer.h"
#include "pidloc/backend/g2o_writer.h"

namespace pidloc {
namespace {

// A factor that pidloc does not have: the map-frame easting of the body alone (a kilometre post
// along a north-south road, say). e = p_x - x_m; in the tangent x [+] d = (p + d_p, ...) its
// Jacobian is [1 0 0 0 0 0].
class EastingFactor final : public UnaryPoseFactor<EastingFactor, 1> {
 public:
  EastingFactor(double measured, double sigma, const MEstimator& estimator = MEstimator::none())
      : UnaryPoseFactor(RobustNoise<1>(GaussianNoise<1>::fromSigmas(Error(sigma)), estimator)),
        measured_(measured) {}
  Error error(const Pose3& x, Jacobian* H = nullptr) const {
    if (H) *H = Jacobian::Unit(0);
    return Error(x.translation().x() - measured_);
  }

 private:
  double measured_;
};

Matrix6d odometryCovariance() {
  return (Vector6d() << 1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6).finished().asDiagonal();
}

Pose3 step(double forward, double yaw) {
  return toPose3({forward, 0.0, yaw});
}

std::unique_ptr<AbsolutePoseFactor> fix(const Pose2& pose, double sigma_xy = 1.5) {
  return std::make_unique<AbsolutePoseFactor>(
      pose, RobustNoise<3>(
                GaussianNoise3::fromCovariance(
                    Eigen::Vector3d(sigma_xy * sigma_xy, sigma_xy * sigma_xy, 7e-4).asDiagonal()),
                MEstimator::huber()));
}

const GatePolicy kFixGate{"absolute", 0.99, 5};
const GatePolicy kEastingGate{"easting", 0.99, 2};

// A window started at the origin with a tight prior, then `poses` more one metre apart (a slow
// left turn), each with odometry from the one before, all through update().
SlidingWindowSmoother chain(Key poses, const WindowConfig& config = {}) {
  SlidingWindowSmoother s(config);
  NewFactors first;
  first.addUnary(0, std::make_unique<PriorFactor>(Pose3::Identity(), Matrix6d::Identity() * 1e-4));
  s.update(std::move(first), {{0, Pose3::Identity()}});
  Pose3 value = Pose3::Identity();
  for (Key k = 1; k <= poses; ++k) {
    value = value * step(1.0, 0.02);
    NewFactors factors;
    factors.addRelative(k - 1, k, step(1.0, 0.02), odometryCovariance());
    s.update(std::move(factors), {{k, value}});
  }
  return s;
}

TEST(SlidingWindowSmoother, ANewMeasurementTypeIsOneFactorWithItsOwnGate) {
  SlidingWindowSmoother s = chain(10);

  // The easting pulls the pose it measures, and a fix beside it goes through its own stream.
  NewFactors factors;
  factors.addRelative(10, 11, step(1.0, 0.02), odometryCovariance());
  const Pose3 predicted = s.estimate(10) * step(1.0, 0.02);
  const double offset = 0.3;
  factors.addUnary(11, std::make_unique<EastingFactor>(predicted.translation().x() + offset, 0.1),
                   kEastingGate);
  factors.addUnary(11, fix(toPose2(predicted)), kFixGate);
  UpdateResult r = s.update(std::move(factors), {{11, predicted}});
  ASSERT_EQ(r.unaries.size(), 2u);
  EXPECT_EQ(r.unaries[0].stream, "easting");
  EXPECT_EQ(r.unaries[0].decision, GateDecision::kAccepted);
  EXPECT_GT(r.unaries[0].mahalanobis_squared, 0.0);
  EXPECT_EQ(r.unaries[1].stream, "absolute");
  EXPECT_EQ(r.unaries[1].decision, GateDecision::kAccepted);
  const double pulled = s.estimate(11).translation().x() - predicted.translation().x();
  EXPECT_GT(pulled, 0.2 * offset);
  EXPECT_LT(pulled, offset);

  // A gross easting fails its gate twice; the third in a row is let through (its streak is 2),
  // while the fixes' stream, interleaved, is untouched by the easting's streak.
  std::vector<GateDecision> easting, fixes;
  for (Key k = 12; k <= 14; ++k) {
    NewFactors f;
    f.addRelative(k - 1, k, step(1.0, 0.02), odometryCovariance());
    const Pose3 value = s.estimate(k - 1) * step(1.0, 0.02);
    f.addUnary(k, std::make_unique<EastingFactor>(value.translation().x() + 25.0, 0.2),
               kEastingGate);
    f.addUnary(k, fix(toPose2(value)), kFixGate);
    r = s.update(std::move(f), {{k, value}});
    easting.push_back(r.unaries[0].decision);
    fixes.push_back(r.unaries[1].decision);
  }
  EXPECT_EQ(easting,
            (std::vector<GateDecision>{GateDecision::kRejectedByGate, GateDecision::kRejectedByGate,
                                       GateDecision::kAccepted}));
  EXPECT_EQ(fixes, std::vector<GateDecision>(3, GateDecision::kAccepted));

  // The window's graph exports what has an edge type (the prior, the fixes) and leaves the
  // easting out.
  const PoseGraph graph = s.windowGraph();
  EXPECT_EQ(graph.absolutes.size(), 4u);
  EXPECT_EQ(graph.priors.size(), 1u);
  EXPECT_EQ(graph.relatives.size(), 14u);
}

TEST(SlidingWindowSmoother, ARobustFactorIsRobustInTheWindow) {
  // The same gross easting, ungated, once Gaussian and once with Huber: the Huber one moves the
  // pose by about k sigma, the Gaussian one by most of the 10 m.
  const auto moved = [](const MEstimator& estimator) {
    SlidingWindowSmoother s = chain(5);
    const double before = s.estimate(5).translation().x();
    NewFactors f;
    f.addUnary(5, std::make_unique<EastingFactor>(before + 10.0, 0.05, estimator));
    EXPECT_EQ(f.unaries[0].loss() != nullptr, estimator.kind() != MEstimator::Kind::kNone);
    s.update(std::move(f));
    return s.estimate(5).translation().x() - before;
  };
  const double gaussian = moved(MEstimator::none());
  const double huber = moved(MEstimator::huber());
  EXPECT_GT(gaussian, 5.0);
  EXPECT_LT(huber, 0.5 * gaussian);
}

TEST(SlidingWindowSmoother, SeveralPosesInOneUpdateAndALateMeasurement) {
  SlidingWindowSmoother s = chain(3);
  NewFactors f;
  NewValues values;
  Pose3 value = s.estimate(3);
  for (Key k = 4; k <= 6; ++k) {
    value = value * step(1.0, 0.02);
    values[k] = value;
    f.addRelative(k - 1, k, step(1.0, 0.02), odometryCovariance());
  }
  Pose2 off = toPose2(values[5]);
  off.y += 0.2;
  f.addUnary(5, fix(off, 0.1), kFixGate);
  const UpdateResult r = s.update(std::move(f), values);
  ASSERT_EQ(r.unaries.size(), 1u);
  EXPECT_EQ(r.unaries[0].key, 5);
  EXPECT_EQ(r.unaries[0].decision, GateDecision::kAccepted);
  EXPECT_EQ(s.windowKeys(), (std::vector<Key>{0, 1, 2, 3, 4, 5, 6}));
  const double pulled = toPose2(s.estimate(5)).y - toPose2(values[5]).y;
  EXPECT_GT(pulled, 0.04);
  EXPECT_LT(pulled, 0.2);

  // A late fix on a pose already in the window is gated against its window marginal.
  NewFactors late;
  Pose2 gross = toPose2(s.estimate(2));
  gross.x += 30.0;
  late.addUnary(2, fix(gross, 0.5), kFixGate);
  const UpdateResult rejected = s.update(std::move(late));
  EXPECT_EQ(rejected.unaries[0].decision, GateDecision::kRejectedByGate);
  EXPECT_GT(rejected.unaries[0].mahalanobis_squared, 1000.0);
  EXPECT_LT(std::abs(toPose2(s.estimate(2)).x - (gross.x - 30.0)), 0.05);
}

TEST(SlidingWindowSmoother, ALagInSecondsMarginalizesByTimestamp) {
  WindowConfig config;
  config.window_size = 100;
  config.lag_s = 2.5;
  SlidingWindowSmoother s(config);
  NewFactors first;
  first.addUnary(0, std::make_unique<PriorFactor>(Pose3::Identity(), Matrix6d::Identity() * 1e-4));
  s.update(std::move(first), {{0, Pose3::Identity()}}, {{0, 0.0}});
  std::vector<Key> left;
  for (Key k = 1; k <= 9; ++k) {
    NewFactors f;
    f.addRelative(k - 1, k, step(1.0, 0.0), odometryCovariance());
    const UpdateResult r =
        s.update(std::move(f), {{k, step(double(k), 0.0)}}, {{k, double(k)}});  // 1 Hz
    left.insert(left.end(), r.marginalized.begin(), r.marginalized.end());
  }
  EXPECT_EQ(s.windowKeys(), (std::vector<Key>{7, 8, 9}));  // 6.5 s and later
  EXPECT_EQ(left, (std::vector<Key>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(s.trajectory().size(), 10u);
  EXPECT_NEAR(s.estimate(9).translation().x(), 9.0, 1e-6);

  NewFactors f;
  f.addRelative(9, 10, step(1.0, 0.0), odometryCovariance());
  EXPECT_THROW(s.update(std::move(f), {{10, step(10.0, 0.0)}}), std::invalid_argument);
  EXPECT_EQ(s.windowKeys(), (std::vector<Key>{7, 8, 9}));
}

TEST(SlidingWindowSmoother, RejectsUpdatesItCannotPlaceAndChangesNothing) {
  SlidingWindowSmoother s = chain(4);
  const std::vector<Key> keys = s.windowKeys();
  const Pose3 newest = s.estimate(4);
  const auto bad = [&](NewFactors f, const NewValues& values, const KeyTimestamps& times = {}) {
    EXPECT_THROW(s.update(std::move(f), values, times), std::invalid_argument);
  };
  const Pose3 next = newest * step(1.0, 0.0);
  {
    NewFactors f;  // a new key that is not the newest
    f.addRelative(4, 3, step(1.0, 0.0), odometryCovariance());
    bad(std::move(f), {{3, next}});
  }
  {
    NewFactors f;  // a factor on a key that is neither in the window nor new
    f.addRelative(4, 9, step(1.0, 0.0), odometryCovariance());
    bad(std::move(f), {{5, next}});
  }
  {
    NewFactors f;  // a new key no relative factor reaches
    f.addUnary(5, fix(toPose2(next)), kFixGate);
    bad(std::move(f), {{5, next}});
  }
  {
    NewFactors f;  // a non-positive-definite odometry covariance
    Matrix6d not_pd = odometryCovariance();
    not_pd(2, 2) = -1.0;
    f.addRelative(4, 5, step(1.0, 0.0), not_pd);
    f.addUnary(5, fix(toPose2(next)), kFixGate);
    bad(std::move(f), {{5, next}});
  }
  {
    NewFactors f;  // a timestamp for a pose that is not new
    f.addRelative(4, 5, step(1.0, 0.0), odometryCovariance());
    bad(std::move(f), {{5, next}}, {{2, 1.0}});
  }
  EXPECT_THROW(UnaryMeasurement(5, fix(toPose2(next)), GatePolicy{"absolute", 1.0, 0}),
               std::invalid_argument);
  EXPECT_THROW(UnaryMeasurement(5, std::unique_ptr<EastingFactor>(), kEastingGate),
               std::invalid_argument);
  EXPECT_EQ(s.windowKeys(), keys);
  EXPECT_TRUE(s.estimate(4).isApprox(newest));

  SlidingWindowSmoother empty;
  NewFactors f;  // the first pose has no prediction to gate against
  f.addUnary(0, fix({0.0, 0.0, 0.0}), kFixGate);
  EXPECT_THROW(empty.update(std::move(f), {{0, Pose3::Identity()}}), std::invalid_argument);
  EXPECT_TRUE(empty.empty());
  EXPECT_THROW(empty.newestKey(), std::logic_error);
  EXPECT_THROW(SlidingWindowSmoother(WindowConfig{0}), std::invalid_argument);
}

// The update reports its solve as GTSAM's ISAM2Result / FixedLagSmoother::Result do. The chain
// is at its optimum and the new pose at its odometry's prediction, so the solve starts at the
// new fix's cost alone, moves the pose and lowers the cost; with one iteration allowed it stops
// before converging.
TEST(SlidingWindowSmoother, AnUpdateReportsItsSolve) {
  const auto pulled = [](int max_iterations) {
    WindowConfig config;
    config.max_iterations = max_iterations;
    SlidingWindowSmoother s(config);
    NewFactors first;
    first.addUnary(0,
                   std::make_unique<PriorFactor>(Pose3::Identity(), Matrix6d::Identity() * 1e-4));
    s.update(std::move(first), {{0, Pose3::Identity()}});
    for (Key k = 1; k <= 5; ++k) {
      NewFactors f;
      f.addRelative(k - 1, k, step(1.0, 0.02), odometryCovariance());
      s.update(std::move(f), {{k, s.estimate(k - 1) * step(1.0, 0.02)}});
    }
    NewFactors f;
    f.addRelative(5, 6, step(1.0, 0.02), odometryCovariance());
    const Pose3 predicted = s.estimate(5) * step(1.0, 0.02);
    Pose2 off = toPose2(predicted);
    off.y += 0.3;  // 3 sigma of the fix, 2.3 of the innovation: inside the gate, in Huber's tail
    f.addUnary(6, fix(off, 0.1), kFixGate);
    const UpdateResult r = s.update(std::move(f), {{6, predicted}});
    EXPECT_EQ(r.unaries[0].decision, GateDecision::kAccepted);
    const double fix_cost = fix(off, 0.1)->noiseModel().loss(Eigen::Vector3d(0.0, 0.3, 0.0));
    EXPECT_NEAR(r.initial_cost, fix_cost, 1e-6 * fix_cost);
    EXPECT_GT(toPose2(s.estimate(6)).y - toPose2(predicted).y, 0.05);
    return r;
  };
  const UpdateResult converged = pulled(50);
  EXPECT_GT(converged.iterations, 0);
  EXPECT_LT(converged.final_cost, 0.9 * converged.initial_cost);
  EXPECT_GE(converged.final_cost, 0.0);
  EXPECT_TRUE(converged.converged);
  const UpdateResult stopped = pulled(1);
  EXPECT_EQ(stopped.iterations, 1);
  EXPECT_LT(stopped.final_cost, stopped.initial_cost);
  EXPECT_FALSE(stopped.converged);

  // An update that adds nothing runs no solve.
  SlidingWindowSmoother s = chain(2);
  const UpdateResult nothing = s.update(NewFactors{});
  EXPECT_EQ(nothing.iterations, 0);
  EXPECT_FALSE(nothing.converged);
  EXPECT_EQ(nothing.initial_cost, 0.0);
}

// As GTSAM's testBatchFixedLagSmoother: the window's estimate against batch solves of the same
// factors. A drive up a 2 % slope with a slow turn and tilted odometry, keyframes at every pose:
// fixes (deterministic 0.3 m "noise") every 4 poses, gravity every 3, a DEM height every 5.
constexpr double kSlope = 0.02, kBody = 0.9;

Pose3 truthAt(Key k) {
  Pose3 pose = toPose3({0.0, 0.0, 0.0}, kBody);
  for (Key i = 1; i <= k; ++i) pose = pose * step(1.0, 0.03);
  pose.translation().z() = kBody + kSlope * pose.translation().x();
  return pose;
}

SlidingWindowSmoother smootherOverNoisyDrive(int window_size, Key poses) {
  WindowConfig config;
  config.window_size = window_size;
  config.max_iterations = 50;  // converged, so that only the marginalization can differ
  SlidingWindowSmoother s(config);
  NewFactors first;
  first.addUnary(0, std::make_unique<PriorFactor>(truthAt(0), Matrix6d::Identity() * 1e-4));
  s.update(std::move(first), {{0, truthAt(0)}});
  Pose3 tilt = Pose3::Identity();
  tilt.linear() = Eigen::AngleAxisd(0.002, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (Key k = 1; k <= poses; ++k) {
    const Pose3 odometry = truthAt(k - 1).inverse() * truthAt(k) * tilt;  // pitches 0.1 deg/m
    NewFactors f;
    f.addRelative(k - 1, k, odometry, odometryCovariance());
    const double e = 0.3 * std::sin(1.7 * double(k));  // deterministic "noise"
    const Pose2 t = toPose2(truthAt(k));
    if (k % 4 == 0) f.addUnary(k, fix({t.x + e, t.y - e, t.yaw}));
    if (k % 3 == 0) {
      f.addUnary(k, std::make_unique<GravityFactor>(truthAt(k).linear().transpose().col(2), 0.01,
                                                    MEstimator::huber()));
    }
    if (k % 5 == 0) {
      TerrainPlane plane;
      plane.centre = Eigen::Vector2d(t.x, t.y);
      plane.height = kSlope * t.x + 0.1 * e;
      plane.gradient = Eigen::Vector2d(kSlope, 0.0);
      f.addUnary(k, std::make_unique<HeightFactor>(plane, kBody, 0.2, MEstimator::huber()));
    }
    s.update(std::move(f), {{k, s.estimate(k - 1) * odometry}});
  }
  return s;
}

BatchOptions sameLossesAsTheWindow() {
  BatchOptions options;  // Huber on fixes, gravity and height, as above
  options.gate_confidence = 0.0;
  options.max_iterations = 100;
  return options;
}

TEST(SlidingWindowSmoother, WithoutMarginalizationItIsTheBatchSolution) {
  const SlidingWindowSmoother s = smootherOverNoisyDrive(100, 40);  // every pose in the window
  const PoseGraph drive = s.driveGraph();
  EXPECT_EQ(drive.absolutes.size(), 10u);
  EXPECT_EQ(drive.gravities.size(), 13u);
  EXPECT_EQ(drive.heights.size(), 8u);
  const BatchResult batch = optimizeBatch(drive, sameLossesAsTheWindow());
  ASSERT_TRUE(batch.usable);
  for (const auto& [key, pose] : s.trajectory()) {
    EXPECT_LT((pose.translation() - batch.poses.at(key).translation()).norm(), 1e-6) << key;
    EXPECT_LT(localCoordinates(pose, batch.poses.at(key)).tail<3>().norm(), 1e-6) << key;
  }
}

TEST(SlidingWindowSmoother, TheWindowIsTheBatchSolutionOfItsGraphWithTheMarginalizationPrior) {
  const SlidingWindowSmoother s = smootherOverNoisyDrive(10, 40);  // 30 poses marginalized
  const PoseGraph window = s.windowGraph();
  ASSERT_EQ(window.poses.size(), 10u);
  ASSERT_EQ(window.priors.size(), 1u);  // the marginalization prior
  EXPECT_FALSE(window.gravities.empty());
  EXPECT_FALSE(window.heights.empty());
  PoseGraph perturbed = window;  // start the batch away from the window's answer
  for (auto& [key, pose] : perturbed.poses) pose = pose * step(0.5, 0.01);
  const BatchResult batch = optimizeBatch(perturbed, sameLossesAsTheWindow());
  ASSERT_TRUE(batch.usable);
  // Not to 1e-6: the window's marginalization prior keeps its Jacobian from when it was made
  // (first-estimate Jacobians), the exported prior edge relinearizes; they differ to second
  // order in how far the window moved since.
  for (const Key key : s.windowKeys()) {
    EXPECT_LT((s.estimate(key).translation() - batch.poses.at(key).translation()).norm(), 1e-3)
        << key;
  }
  // And against the batch solve of the whole drive, which relinearizes what the window froze:
  // the same to within the marginalization's linearization error, far below the fixes' 0.3 m.
  // That error is 5 mm here, where gravity keeps turning back the odometry's 0.1 deg/m pitch
  // after the Jacobians were frozen, and below 1 mm on the same drive with level odometry.
  // (A window that dropped its marginalization prior would be off by the drive's drift.)
  const BatchResult full =
      optimizeBatch(smootherOverNoisyDrive(100, 40).driveGraph(), sameLossesAsTheWindow());
  double largest = 0.0;
  for (const Key key : s.windowKeys()) {
    largest = std::max(largest,
                       (s.estimate(key).translation() - full.poses.at(key).translation()).norm());
  }
  EXPECT_LT(largest, 1e-2) << "largest difference " << largest << " m";
  // The g2o file of the same window leaves gravity and height out (no standard type).
  const std::string g2o = toG2oString(window);
  EXPECT_EQ(g2o.find("GRAVITY"), std::string::npos);
  EXPECT_NE(g2o.find("EDGE_SE3_PRIOR"), std::string::npos);
}

}  // namespace
}  // namespace pidloc
