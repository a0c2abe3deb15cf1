#include "pidloc/backend/keyframe_smoother.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <stdexcept>

#include "pidloc/backend/g2o_writer.h"
#include "pidloc/factors/add_factor.h"
#include "pidloc/factors/pose_manifold.h"

namespace pidloc {
namespace {

Matrix6d odometryCovariance() {
  return (Vector6d() << 1e-3, 1e-3, 1e-3, 1e-6, 1e-6, 1e-6).finished().asDiagonal();
}

Pose3 step(double forward, double yaw) {
  return toPose3({forward, 0.0, yaw});
}

AbsoluteMeasurement fix(double x, double y, double yaw) {
  return {{x, y, yaw}, Eigen::Vector3d(2.25, 2.25, 7e-4).asDiagonal()};
}

KeyframeSmoother started(const SmootherConfig& config = {}) {
  KeyframeSmoother s(config);
  s.initialize(0, Pose3::Identity(), Matrix6d::Identity() * 1e-4);
  return s;
}

TEST(KeyframeSmoother, KeepsTheWindowSizeAndMakesKeyframesByDistance) {
  SmootherConfig config;
  config.window.window_size = 5;
  config.keyframe_distance_m = 1.0;
  KeyframeSmoother s(config);
  s.initialize(0, Pose3::Identity(), Matrix6d::Identity() * 1e-4);
  int keyframes = 1;
  for (Key k = 1; k <= 40; ++k) {
    const SmootherUpdate u = s.addFrame(k, step(0.6, 0.0), odometryCovariance());
    keyframes += u.keyframe;
    EXPECT_LE(s.window().windowKeys().size(), 5u);
    EXPECT_NEAR(u.pose.translation().x(), 0.6 * k, 1e-6);
    EXPECT_TRUE(u.covariance.allFinite());
  }
  EXPECT_EQ(keyframes, 21);  // every second 0.6 m step crosses 1 m
  EXPECT_EQ(s.window().windowKeys().size(), 5u);
  EXPECT_EQ(s.window().trajectory().size(), 21u);
  // Covariance grows with distance when nothing but odometry comes.
  EXPECT_GT(s.currentCovariance()(1, 1), 1e-4);
}

TEST(KeyframeSmoother, AFixPullsTheEstimateAndTheGateRejectsAGrossOne) {
  KeyframeSmoother s = started();
  for (Key k = 1; k <= 10; ++k) s.addFrame(k, step(1.0, 0.0), odometryCovariance());
  const SmootherUpdate good =
      s.addFrame(11, step(1.0, 0.0), odometryCovariance(), fix(11.5, 0.5, 0.0));
  EXPECT_EQ(good.absolute, GateDecision::kAccepted);
  EXPECT_GT(good.pose.translation().y(), 0.0);
  const SmootherUpdate bad =
      s.addFrame(12, step(1.0, 0.0), odometryCovariance(), fix(42.0, 30.0, 0.0));
  EXPECT_EQ(bad.absolute, GateDecision::kRejectedByGate);
  EXPECT_GT(bad.absolute_mahalanobis_squared, 100.0);
  EXPECT_LT(bad.pose.translation().y(), 1.0);
  // A late fix for a keyframe still in the window.
  const SmootherUpdate late = s.addAbsolute(10, fix(10.0, 0.2, 0.0));
  EXPECT_EQ(late.absolute, GateDecision::kAccepted);
}

TEST(KeyframeSmoother, GravityHoldsTheTiltThatOdometryLetsDrift) {
  // Level ground, but every odometry step pitches the vehicle by 0.2 degrees too much (and
  // claims a tilt sigma of 0.2 degrees per step). Alone, the pitch error grows to 40 degrees
  // over 200 steps and the height with it; gravity measurements every fifth step (level, 0.5
  // degree sigma) keep both bounded, long after their keyframes left the 8-keyframe window.
  const double bias = 0.2 * M_PI / 180.0;
  Pose3 biased = step(0.6, 0.0);
  biased.linear() = Eigen::AngleAxisd(-bias, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Matrix6d covariance =
      (Vector6d() << 1e-4, 1e-4, 1e-4, 1.22e-5, 1.22e-5, 1.22e-5).finished().asDiagonal();
  SmootherConfig config;
  config.window.window_size = 8;
  KeyframeSmoother alone = started(config), levelled = started(config);
  int gravity_keyframes = 0;
  for (Key k = 1; k <= 200; ++k) {
    alone.addFrame(k, biased, covariance);
    std::optional<GravityMeasurement> gravity;
    if (k % 5 == 0) gravity = GravityMeasurement{Eigen::Vector3d::UnitZ(), 0.5 * M_PI / 180.0};
    const SmootherUpdate u = levelled.addFrame(k, biased, covariance, std::nullopt, gravity);
    if (gravity) {
      EXPECT_TRUE(u.keyframe) << "a gravity measurement makes a keyframe, frame " << k;
      EXPECT_EQ(u.gravity, GateDecision::kAccepted);
      ++gravity_keyframes;
    } else {
      EXPECT_EQ(u.gravity, GateDecision::kNone);
    }
  }
  const auto pitch = [](const Pose3& pose) { return rollPitchYawOf(pose.linear()).y(); };
  EXPECT_GT(std::abs(pitch(alone.currentPose())), 30.0 * M_PI / 180.0);
  EXPECT_GT(std::abs(alone.currentPose().translation().z()), 20.0);
  EXPECT_LT(std::abs(pitch(levelled.currentPose())), 1.0 * M_PI / 180.0);
  EXPECT_LT(std::abs(levelled.currentPose().translation().z()), 3.0);
  EXPECT_EQ(gravity_keyframes, 40);
  EXPECT_THROW(levelled.addFrame(201, biased, covariance, std::nullopt,
                                 GravityMeasurement{Eigen::Vector3d::UnitZ(), 0.0}),
               std::invalid_argument);
  EXPECT_EQ(levelled.lastKey(), Key{200});  // the bad call changed nothing
  // A reading 20 degrees off the well-held tilt fails the chi-square(2) gate.
  const SmootherUpdate tilted = levelled.addFrame(
      201, biased, covariance, std::nullopt,
      GravityMeasurement{Eigen::Vector3d(std::sin(0.35), 0.0, std::cos(0.35)), 0.5 * M_PI / 180});
  EXPECT_EQ(tilted.gravity, GateDecision::kRejectedByGate);
  EXPECT_LT(std::abs(pitch(tilted.pose)), 1.0 * M_PI / 180.0);
  // After max_consecutive_gravity_rejections (1) the next one is let through: a streak says the
  // window's tilt, not the accelerometer, has gone wrong.
  const SmootherUpdate again = levelled.addFrame(
      202, biased, covariance, std::nullopt,
      GravityMeasurement{Eigen::Vector3d(std::sin(0.35), 0.0, std::cos(0.35)), 0.5 * M_PI / 180});
  EXPECT_EQ(again.gravity, GateDecision::kAccepted);
}

TEST(KeyframeSmoother, HeightMeasurementsHoldZOnASlope) {
  // Up a 3 % slope to the east; odometry climbs 1 cm too much per 0.6 m step (claiming 1 cm).
  // Alone, z is 2 m off after 200 steps; a DEM plane every tenth step (0.3 m sigma) holds it.
  constexpr double kSlope = 0.03, kBody = 0.92;
  Pose3 step_up = step(0.6, 0.0);
  step_up.translation().z() = 0.6 * kSlope + 0.01;
  const Matrix6d covariance =
      (Vector6d() << 1e-4, 1e-4, 1e-4, 1e-8, 1e-8, 1e-8).finished().asDiagonal();
  SmootherConfig config;
  config.window.window_size = 8;
  const auto start = [&] {
    KeyframeSmoother s(config);
    Pose3 first = Pose3::Identity();
    first.translation().z() = kBody;
    s.initialize(0, first, Matrix6d::Identity() * 1e-4);
    return s;
  };
  KeyframeSmoother alone = start(), held = start();
  for (Key k = 1; k <= 200; ++k) {
    alone.addFrame(k, step_up, covariance);
    std::optional<HeightMeasurement> height;
    if (k % 10 == 0) {
      TerrainPlane plane;
      plane.centre = Eigen::Vector2d(0.6 * k, 0.0);
      plane.height = kSlope * 0.6 * k;
      plane.gradient = Eigen::Vector2d(kSlope, 0.0);
      height = HeightMeasurement{plane, kBody, 0.3};
    }
    const SmootherUpdate u =
        held.addFrame(k, step_up, covariance, std::nullopt, std::nullopt, height);
    EXPECT_EQ(u.height, height ? GateDecision::kAccepted : GateDecision::kNone);
  }
  const double truth = kSlope * 0.6 * 200 + kBody;
  EXPECT_GT(alone.currentPose().translation().z() - truth, 1.5);
  EXPECT_LT(std::abs(held.currentPose().translation().z() - truth), 0.3);
}

// The smoother's marginal covariance against Ceres' own Covariance of the same problem: the
// window's graph (its odometry, fixes and marginalization prior) at the smoother's estimate.
TEST(KeyframeSmoother, MarginalCovarianceEqualsCeresCovarianceOfTheWindowsGraph) {
  SmootherConfig config;
  config.window.window_size = 10;  // 30 frames: the oldest 20 are marginalized into the prior
  KeyframeSmoother s = started(config);
  Pose3 truth = Pose3::Identity();
  for (Key k = 1; k <= 30; ++k) {
    truth = truth * step(1.0, 0.02);
    const Pose2 t = toPose2(truth);
    s.addFrame(k, step(1.0, 0.02), odometryCovariance(),
               k % 5 == 0 ? std::optional<AbsoluteMeasurement>(fix(t.x + 0.2, t.y - 0.1, t.yaw))
                          : std::nullopt);
  }
  const PoseGraph g = s.window().windowGraph();
  std::map<Key, std::array<double, kPoseAmbientSize>> x;
  ceres::Problem problem;
  for (const auto& [key, pose] : g.poses) {
    poseToParameters(pose, x[key].data());
    problem.AddParameterBlock(x[key].data(), kPoseAmbientSize, new PoseManifold);
  }
  for (const RelativeEdge& e : g.relatives)
    addFactor(&problem, std::make_unique<RelativePoseFactor>(e.measured, e.covariance),
              x[e.from].data(), x[e.to].data());
  for (const PriorEdge& e : g.priors)
    addFactor(&problem, std::make_unique<PriorFactor>(e.measured, e.covariance), x[e.key].data());
  for (const AbsoluteEdge& e : g.absolutes)
    addFactor(&problem, std::make_unique<AbsolutePoseFactor>(e.measured, e.covariance),
              x[e.key].data());
  ceres::Covariance covariance{ceres::Covariance::Options()};
  const std::vector<std::pair<const double*, const double*>> wanted{{x[30].data(), x[30].data()}};
  ASSERT_TRUE(covariance.Compute(wanted, &problem));
  Matrix6d theirs;
  covariance.GetCovarianceBlockInTangentSpace(x[30].data(), x[30].data(), theirs.data());
  const Matrix6d ours = s.window().marginalCovariance(30);
  EXPECT_LT((ours - theirs).norm(), 1e-3 * theirs.norm()) << ours << "\n\n" << theirs;
  EXPECT_TRUE(ours.isApprox(s.currentCovariance(), 1e-9));  // the newest frame is a keyframe
}

TEST(KeyframeSmoother, RejectsBadConfig) {
  SmootherConfig zero;
  zero.window.window_size = 0;
  EXPECT_THROW(KeyframeSmoother{zero}, std::invalid_argument);
  SmootherConfig negative;
  negative.keyframe_distance_m = -1.0;
  EXPECT_THROW(KeyframeSmoother{negative}, std::invalid_argument);
}

TEST(KeyframeSmoother, BadCallsDoNotMutate) {
  KeyframeSmoother s = started();
  for (Key k = 1; k <= 5; ++k) s.addFrame(k, step(1.0, 0.0), odometryCovariance());
  const Pose3 before = s.currentPose();
  const std::vector<Key> keys = s.window().windowKeys();
  const Key last = s.lastKey();

  Pose3 nan_step = step(1.0, 0.0);
  nan_step.translation().x() = std::nan("");
  EXPECT_THROW(s.addFrame(6, nan_step, odometryCovariance()), std::invalid_argument);
  Matrix6d not_pd = odometryCovariance();
  not_pd(0, 0) = -1.0;
  EXPECT_THROW(s.addFrame(6, step(1.0, 0.0), not_pd), std::invalid_argument);
  EXPECT_THROW(s.addFrame(6, step(1.0, 0.0), odometryCovariance(), fix(std::nan(""), 0, 0)),
               std::invalid_argument);
  AbsoluteMeasurement singular = fix(6, 0, 0);
  singular.covariance(2, 2) = 0.0;
  EXPECT_THROW(s.addFrame(6, step(1.0, 0.0), odometryCovariance(), singular),
               std::invalid_argument);
  EXPECT_THROW(s.addFrame(5, step(1.0, 0.0), odometryCovariance()), std::invalid_argument);
  EXPECT_THROW(s.addAbsolute(999, fix(0, 0, 0)), std::out_of_range);
  EXPECT_THROW(s.window().estimate(999), std::out_of_range);
  EXPECT_THROW(s.window().marginalCovariance(999), std::out_of_range);
  EXPECT_THROW(s.initialize(0, Pose3::Identity(), Matrix6d::Identity()), std::logic_error);

  EXPECT_TRUE(s.currentPose().isApprox(before));
  EXPECT_EQ(s.window().windowKeys(), keys);
  EXPECT_EQ(s.lastKey(), last);
  EXPECT_NO_THROW(s.addFrame(6, step(1.0, 0.0), odometryCovariance()));

  KeyframeSmoother fresh;
  EXPECT_THROW(fresh.addFrame(1, step(1.0, 0.0), odometryCovariance()), std::logic_error);
  EXPECT_THROW(fresh.initialize(0, Pose3::Identity(), not_pd), std::invalid_argument);
  EXPECT_FALSE(fresh.initialized());
}

TEST(KeyframeSmoother, ExportsItsWindowAsAPoseGraph) {
  SmootherConfig config;
  config.window.window_size = 4;
  KeyframeSmoother s(config);
  s.initialize(0, Pose3::Identity(), Matrix6d::Identity() * 1e-4);
  for (Key k = 1; k <= 8; ++k) {
    s.addFrame(k, step(1.0, 0.05), odometryCovariance(),
               k % 3 == 0 ? std::optional<AbsoluteMeasurement>(fix(k, 0.0, 0.0)) : std::nullopt);
  }
  const PoseGraph g = s.window().windowGraph();
  EXPECT_EQ(g.poses.size(), 4u);
  EXPECT_EQ(g.relatives.size(), 3u);
  ASSERT_EQ(g.priors.size(), 1u);  // the marginalization prior, as a 6-DoF prior edge
  EXPECT_EQ(g.priors[0].key, s.window().windowKeys().front());
  EXPECT_LT(localCoordinates(g.priors[0].measured, g.poses.begin()->second).norm(), 0.5);
  // Written as g2o, the exported window is its poses, the odometry between them and its
  // priors (the marginalization prior on the oldest pose, one per fix).
  const std::vector<Key> keys = s.window().windowKeys();
  std::vector<Key> vertices, prior_keys;
  std::vector<std::pair<Key, Key>> odometry;
  std::istringstream lines(toG2oString(g));
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string tag;
    Key a = -1, b = -1;
    words >> tag >> a >> b;
    if (tag == "VERTEX_SE3:QUAT") vertices.push_back(a);
    if (tag == "EDGE_SE3:QUAT") odometry.emplace_back(a, b);
    if (tag == "EDGE_SE3_PRIOR") prior_keys.push_back(a);
  }
  EXPECT_EQ(vertices, keys);
  ASSERT_EQ(odometry.size(), keys.size() - 1);
  for (std::size_t i = 0; i + 1 < keys.size(); ++i)
    EXPECT_EQ(odometry[i], std::make_pair(keys[i], keys[i + 1]));
  ASSERT_EQ(prior_keys.size(), 1u + g.absolutes.size());
  EXPECT_EQ(prior_keys.front(), keys.front());
}

// The whole drive, not only the window: every keyframe at the estimate it left the window with,
// the initial prior, an odometry edge between each pair of consecutive keyframes, every fix.
TEST(KeyframeSmoother, ExportsTheWholeDriveWithoutMarginalization) {
  SmootherConfig config;
  config.window.window_size = 4;
  KeyframeSmoother s(config);
  s.initialize(0, Pose3::Identity(), Matrix6d::Identity() * 1e-4);
  Pose3 truth = Pose3::Identity();
  for (Key k = 1; k <= 12; ++k) {
    truth = truth * step(1.0, 0.05);
    const Pose2 t = toPose2(truth);
    s.addFrame(
        k, step(1.0, 0.05), odometryCovariance(),
        k % 3 == 0 ? std::optional<AbsoluteMeasurement>(fix(t.x + 0.3, t.y, t.yaw)) : std::nullopt);
  }
  const PoseGraph g = s.window().driveGraph();
  ASSERT_EQ(g.poses.size(), 13u);
  ASSERT_EQ(g.relatives.size(), 12u);
  for (std::size_t i = 0; i < g.relatives.size(); ++i) {
    EXPECT_EQ(g.relatives[i].from, Key(i));
    EXPECT_EQ(g.relatives[i].to, Key(i + 1));
    EXPECT_TRUE(g.relatives[i].measured.isApprox(step(1.0, 0.05), 1e-12));
  }
  ASSERT_EQ(g.priors.size(), 1u);  // the initial one: no marginalization prior
  EXPECT_EQ(g.priors[0].key, 0);
  EXPECT_EQ(g.absolutes.size(), 4u);
  for (const auto& [key, pose] : s.window().trajectory())
    EXPECT_TRUE(g.poses.at(key).isApprox(pose, 1e-12)) << key;
  EXPECT_NO_THROW(validatePoseGraph(g));
}

}  // namespace
}  // namespace pidloc
