// The fusion loop on a real simulated drive: every frame is processed whatever the input does,
// each kind of bad input is reported by frame, and the pieces (the odometry's change of frame,
// the initial fix, the configuration, the gap report, the map picture) do what they say.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pidloc/geometry/lie.h"
#include "pidloc/io/data_error.h"
#include "pidloc/io/timestamps.h"
#include "pidloc/pipeline/cross_view_fusion.h"
#include "pidloc/pipeline/map_plot.h"
#include "pidloc/pipeline/run_report.h"
#include "tests/pipeline/pipeline_test_support.h"
#include "tests/support/scratch_dir.h"

namespace pidloc {
namespace {
namespace fs = std::filesystem;
using testing::pipelineData;
using testing::ScratchDir;

Pose3 randomPose(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi[i] = n(rng);
  return retract(Pose3::Identity(), xi);
}

TEST(ConjugatedMotion, CovarianceMatchesFiniteDifferences) {
  std::mt19937 rng(4);
  const Pose3 V = randomPose(rng, 0.8), M = randomPose(rng, 1.0);
  const Pose3 nominal = V * M * V.inverse();
  // Column k of J: the vehicle-motion tangent of a small step along tangent k of M.
  Matrix6d J;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    const Vector6d step = Vector6d::Unit(k) * h;
    J.col(k) = localCoordinates(nominal, V * retract(M, step) * V.inverse()) / h;
  }
  Matrix6d A = Matrix6d::Random();
  const Matrix6d sigma = A * A.transpose() + Matrix6d::Identity();
  const Matrix6d expected = J * sigma * J.transpose();
  EXPECT_LT((conjugatedMotionCovariance(V, M, sigma) - expected).norm(), 1e-4 * expected.norm());
}

TEST(InitialFix, MovesTheTruePoseByTheConfiguredError) {
  InitialFixConfig c;
  c.error_x_m = 3.0;
  c.error_y_m = -2.0;
  c.error_yaw_deg = 5.0;
  Pose3 truth = Pose3::Identity();
  truth.translation() << 10.0, 20.0, 1.0;
  truth.linear() = rotationFromRollPitchYaw(0.02, -0.01, 0.7);
  const Pose3 fix = initialFixPose(truth, c);
  EXPECT_NEAR(fix.translation().x(), 13.0, 1e-12);
  EXPECT_NEAR(fix.translation().y(), 18.0, 1e-12);
  EXPECT_NEAR(fix.translation().z(), 1.0, 1e-12);
  EXPECT_NEAR(wrapAngle(yawOf(fix.linear()) - 0.7), 5.0 * M_PI / 180.0, 1e-9);
  const Matrix6d cov = initialFixCovariance(c);
  EXPECT_NEAR(std::sqrt(cov(0, 0)), c.sigma_xy_m, 1e-12);
  EXPECT_NEAR(std::sqrt(cov(5, 5)), c.sigma_yaw_deg * M_PI / 180.0, 1e-12);
}

TEST(FusionConfig, TheShippedFileHoldsTheDefaults) {
  ConfigFile file = ConfigFile::load(PIDLOC_SOURCE_DIR "/configs/run.yaml");
  const FusionConfig read = readFusionConfig(file.root());
  EXPECT_NO_THROW(file.finish());
  const FusionConfig defaults;
  EXPECT_EQ(read.localization.interval_m, defaults.localization.interval_m);
  EXPECT_EQ(read.localization.model, defaults.localization.model);
  EXPECT_EQ(read.initial_fix.error_x_m, defaults.initial_fix.error_x_m);
  EXPECT_EQ(read.initial_fix.sigma_yaw_deg, defaults.initial_fix.sigma_yaw_deg);
  EXPECT_EQ(read.smoother.window.window_size, defaults.smoother.window.window_size);
  EXPECT_EQ(read.smoother.absolute_loss.kind(), defaults.smoother.absolute_loss.kind());
  EXPECT_EQ(read.smoother.absolute_loss.threshold(), defaults.smoother.absolute_loss.threshold());
  EXPECT_EQ(read.smoother.gate_confidence, defaults.smoother.gate_confidence);
  EXPECT_EQ(read.odometry.initial_threshold, defaults.odometry.initial_threshold);
  EXPECT_EQ(read.odometry_fault.first_frame, defaults.odometry_fault.first_frame);
  EXPECT_EQ(read.odometry_fault.frames, defaults.odometry_fault.frames);
  EXPECT_EQ(read.odometry_fault.along_m, defaults.odometry_fault.along_m);
  EXPECT_EQ(read.odometry_check.enabled, defaults.odometry_check.enabled);
  EXPECT_EQ(read.odometry_check.acceleration_sigma, defaults.odometry_check.acceleration_sigma);
  EXPECT_EQ(read.odometry_check.gate_confidence, defaults.odometry_check.gate_confidence);
  EXPECT_EQ(read.odometry_check.initial_velocity_sigma,
            defaults.odometry_check.initial_velocity_sigma);
  EXPECT_EQ(read.odometry_check.max_rejections_in_row,
            defaults.odometry_check.max_rejections_in_row);
  EXPECT_EQ(read.gravity.enabled, defaults.gravity.enabled);
  EXPECT_EQ(read.gravity.window_s, defaults.gravity.window_s);
  EXPECT_EQ(read.gravity.sigma_deg, defaults.gravity.sigma_deg);
  EXPECT_EQ(read.gravity.max_magnitude_error, defaults.gravity.max_magnitude_error);
  const RelocalizationConfig& r = read.relocalization;
  const RelocalizationConfig& d = defaults.relocalization;
  EXPECT_EQ(r.enabled, d.enabled);
  EXPECT_EQ(r.model, d.model);
  EXPECT_EQ(r.capture_sigma_xy_m, d.capture_sigma_xy_m);
  EXPECT_EQ(r.capture_sigma_yaw_deg, d.capture_sigma_yaw_deg);
  EXPECT_EQ(r.lost_after_rejections, d.lost_after_rejections);
  EXPECT_EQ(r.reanchor, d.reanchor);
  EXPECT_EQ(r.search_interval_m, d.search_interval_m);
  EXPECT_EQ(r.probes, d.probes);
  EXPECT_EQ(r.probe_spacing_m, d.probe_spacing_m);
  EXPECT_EQ(r.passes, d.passes);
  EXPECT_EQ(r.agree_probes, d.agree_probes);
  EXPECT_EQ(r.agree_along_m, d.agree_along_m);
  EXPECT_EQ(r.search_sigma_cross_m, d.search_sigma_cross_m);
  EXPECT_EQ(r.search_sigma_along_m, d.search_sigma_along_m);
  EXPECT_EQ(r.search_sigma_along_unobserved_m, d.search_sigma_along_unobserved_m);
  EXPECT_EQ(r.search_sigma_yaw_deg, d.search_sigma_yaw_deg);
  EXPECT_EQ(r.lookalike_core_sigma_m, d.lookalike_core_sigma_m);
  EXPECT_EQ(r.lookalike_sigma_m, d.lookalike_sigma_m);
  EXPECT_EQ(r.lookalike_weight, d.lookalike_weight);
  EXPECT_EQ(r.agree_searches, d.agree_searches);
  const HypothesisGridConfig& g = r.grid;
  const HypothesisGridConfig& dg = d.grid;
  EXPECT_EQ(g.enabled, dg.enabled);
  EXPECT_EQ(g.cell_m, dg.cell_m);
  EXPECT_EQ(g.cell_yaw_deg, dg.cell_yaw_deg);
  EXPECT_EQ(g.extent_sigmas, dg.extent_sigmas);
  EXPECT_EQ(g.min_extent_m, dg.min_extent_m);
  EXPECT_EQ(g.max_extent_m, dg.max_extent_m);
  EXPECT_EQ(g.min_extent_yaw_deg, dg.min_extent_yaw_deg);
  EXPECT_EQ(g.max_extent_yaw_deg, dg.max_extent_yaw_deg);
  EXPECT_EQ(g.odometry_drift, dg.odometry_drift);
  EXPECT_EQ(g.confidence, dg.confidence);
  EXPECT_EQ(g.min_searches, dg.min_searches);
  EXPECT_EQ(g.component_m, dg.component_m);
  EXPECT_EQ(g.component_yaw_deg, dg.component_yaw_deg);
  EXPECT_EQ(g.overrule_gate_confidence, dg.overrule_gate_confidence);
}

TEST(FusionConfig, UnknownKeysAndBadValuesAreErrors) {
  ConfigFile typo = ConfigFile::parse("localization:\n  interval: 5\n", "run.yaml");
  readFusionConfig(typo.root());
  EXPECT_THROW(typo.finish(), DataError);
  ConfigFile bad = ConfigFile::parse("smoother:\n  absolute_loss: l2\n", "run.yaml");
  EXPECT_THROW(readFusionConfig(bad.root()), DataError);
}

FusionFrame frameWith(std::size_t index, bool fix, GapKind gap) {
  FusionFrame f;
  f.index = index;
  f.gap = gap;
  if (fix) f.fix = FixAttempt{};
  return f;
}

TEST(RunReport, GapsMergeConsecutiveFramesAndFixAttempts) {
  std::vector<FusionFrame> frames;
  for (std::size_t i = 0; i < 30; ++i) {
    const bool fix = i % 5 == 0;
    GapKind gap = GapKind::kNone;
    if (i == 3 || i == 4) gap = GapKind::kScan;
    if (fix && i >= 10 && i <= 20) gap = GapKind::kMap;  // fixes at 10, 15, 20 have no map
    frames.push_back(frameWith(i, fix, gap));
  }
  const nlohmann::json gaps = gapsToJson(frames);
  ASSERT_EQ(gaps.size(), 2u) << gaps.dump();
  EXPECT_EQ(gaps[0]["kind"], "scan");
  EXPECT_EQ(gaps[0]["first_frame"], 3);
  EXPECT_EQ(gaps[0]["last_frame"], 4);
  EXPECT_EQ(gaps[0]["frames"], 2);
  EXPECT_EQ(gaps[1]["kind"], "map");
  EXPECT_EQ(gaps[1]["first_frame"], 10);
  EXPECT_EQ(gaps[1]["last_frame"], 20);
  EXPECT_EQ(gaps[1]["frames"], 3);
  const nlohmann::json fixes = fixesToJson(frames);
  EXPECT_EQ(fixes["attempted"], 6);
  EXPECT_EQ(fixes["skipped"], 6);  // none of them has a measurement
}

// Copies the fixture's date folder (calibration + drive) so a test can break it.
fs::path copyDrive(const ScratchDir& dir) {
  const fs::path date = pipelineData().drive.parent_path();
  fs::copy(date, dir / date.filename().string(), fs::copy_options::recursive);
  return dir / date.filename().string() / pipelineData().drive.filename();
}

struct FusionRun {
  std::vector<FusionFrame> frames;
  std::vector<Pose3> smoothed;
};

FusionConfig fixesEvery(double interval_m) {
  FusionConfig config;
  config.localization.interval_m = interval_m;
  return config;
}

// As `pidloc run` does it: the start fix's velocity seeds the odometry.
FusionRun runFusion(const fs::path& drive, const fs::path& map_path, const FusionConfig& config,
                    const ElevationMap* dem = nullptr) {
  const auto sequence = Sequence::open(drive);
  const SatelliteMap map = SatelliteMap::open(map_path);
  const PidlocLocalizer localizer = PidlocLocalizer::load(pipelineData().model);
  const LocalEnuFrame enu(*SatelliteMap::open(pipelineData().map).origin());
  const Pose3 start = initialFixPose(enu.poseOf(sequence->oxts()->front()), config.initial_fix);
  CrossViewFusion fusion(config, *sequence, map, localizer, start,
                         twistOf(sequence->oxts()->front()), dem);
  FusionRun run;
  while (!fusion.done()) run.frames.push_back(fusion.step());
  run.smoothed = fusion.smoothedTrajectory();
  return run;
}

TEST(CrossViewFusion, GoesOnThroughACorruptScanAndAMissingImageAndNamesThem) {
  ScratchDir dir;
  const fs::path drive = copyDrive(dir);
  const fs::path scan = drive / "velodyne_points" / "data" / "0000000012.bin";
  fs::resize_file(scan, 10);  // not a whole number of points
  fs::remove(drive / "image_02" / "data" / "0000000020.png");

  FusionConfig config = fixesEvery(0.0);  // a fix at every frame
  config.gravity.window_s = 1.0;          // and an accelerometer window every 10 frames
  const FusionRun run = runFusion(drive, pipelineData().map, config);
  ASSERT_EQ(run.frames.size(), 40u);
  ASSERT_EQ(run.smoothed.size(), 40u);
  for (const Pose3& p : run.smoothed) EXPECT_TRUE(p.matrix().allFinite());
  EXPECT_EQ(run.frames[12].gap, GapKind::kScan);
  EXPECT_NE(run.frames[12].warning.find("frame 12"), std::string::npos);
  EXPECT_NE(run.frames[12].warning.find("0000000012.bin"), std::string::npos)
      << run.frames[12].warning;
  EXPECT_TRUE(run.frames[12].odometry_flags & odometry::kOdometryFailed);
  EXPECT_EQ(run.frames[20].gap, GapKind::kImage);
  EXPECT_NE(run.frames[20].warning.find("frame 20"), std::string::npos);
  ASSERT_TRUE(run.frames[20].fix);
  EXPECT_FALSE(run.frames[20].fix->measured);
  std::size_t measured = 0;
  for (const FusionFrame& f : run.frames) {
    ASSERT_TRUE(f.fix);
    measured += f.fix->measured.has_value();
    if (f.index != 12 && f.index != 20) {
      EXPECT_EQ(f.gap, GapKind::kNone) << f.warning;
    }
  }
  EXPECT_EQ(measured, 38u);
  // The failed frame 12 restarted the accelerometer window: the next reading comes window_s
  // (1 s, 10 frames) later.
  std::vector<std::size_t> readings;
  for (const FusionFrame& f : run.frames) {
    if (f.gravity) readings.push_back(f.index);
  }
  ASSERT_FALSE(readings.empty());
  for (std::size_t r : readings) EXPECT_TRUE(r < 12 || r >= 22) << "reading at frame " << r;
  EXPECT_NE(std::find(readings.begin(), readings.end(), 22u), readings.end());
  const nlohmann::json gaps = gapsToJson(run.frames);
  ASSERT_EQ(gaps.size(), 2u) << gaps.dump();
  EXPECT_EQ(gaps[0]["kind"], "scan");
  EXPECT_EQ(gaps[1]["kind"], "image");
}

// A scan that reads but holds (almost) nothing is a gap as an unreadable one is, with its count.
TEST(CrossViewFusion, AnEmptyOrNearlyEmptyScanIsAGapNamedWithItsCount) {
  ScratchDir dir;
  const fs::path drive = copyDrive(dir);
  const fs::path data = drive / "velodyne_points" / "data";
  fs::resize_file(data / "0000000010.bin", 0);       // no point
  fs::resize_file(data / "0000000011.bin", 2 * 16);  // two points (x, y, z, reflectance)
  const FusionRun run = runFusion(drive, pipelineData().map, fixesEvery(1e6));
  ASSERT_EQ(run.frames.size(), 40u);
  for (std::size_t k : {10u, 11u}) {
    EXPECT_EQ(run.frames[k].gap, GapKind::kScan) << "frame " << k;
    EXPECT_TRUE(run.frames[k].odometry_flags & odometry::kOdometryFailed) << "frame " << k;
  }
  EXPECT_NE(run.frames[10].warning.find("holds 0 points"), std::string::npos)
      << run.frames[10].warning;
  EXPECT_NE(run.frames[11].warning.find("0000000011.bin holds 2 points"), std::string::npos)
      << run.frames[11].warning;
  EXPECT_EQ(run.frames[12].gap, GapKind::kNone) << run.frames[12].warning;
  const nlohmann::json gaps = gapsToJson(run.frames);
  ASSERT_EQ(gaps.size(), 1u) << gaps.dump();
  EXPECT_EQ(gaps[0]["kind"], "scan");
  EXPECT_EQ(gaps[0]["first_frame"], 10);
  EXPECT_EQ(gaps[0]["frames"], 2);
}

// A minute missing from the recording: the odometry restarts instead of extrapolating 60 s of
// constant velocity (which put the fused estimate 420 m off), and the window forgets as much as
// a car could have moved, with the gap named.
TEST(CrossViewFusion, ATimeGapRestartsTheOdometryAndTheWindowForgets) {
  ScratchDir dir;
  const fs::path drive = copyDrive(dir);
  for (const char* sensor : {"velodyne_points", "oxts", "image_02"}) {
    const fs::path file = drive / sensor / "timestamps.txt";
    std::vector<Timestamp> stamps = readTimestamps(file);
    for (std::size_t i = 20; i < stamps.size(); ++i)
      stamps[i] = Timestamp::fromSeconds(stamps[i].seconds() + 60.0);
    writeTimestamps(file, stamps);
  }
  const FusionRun run = runFusion(drive, pipelineData().map, fixesEvery(1e6));
  ASSERT_EQ(run.frames.size(), 40u);
  const FusionFrame& gap = run.frames[20];
  EXPECT_EQ(gap.gap, GapKind::kTime);
  EXPECT_NE(gap.warning.find("frame 20: 60.1 s since the previous scan"), std::string::npos)
      << gap.warning;
  EXPECT_TRUE(gap.odometry_flags & odometry::kOdometryInitial);
  // No extrapolation across the gap: the odometry stands still there.
  EXPECT_LT((gap.odometry_pose.translation() - run.frames[19].odometry_pose.translation()).norm(),
            1e-6);
  // The window forgot: 40 m/s for 60 s, 1 sigma.
  EXPECT_GT(std::sqrt(gap.online_covariance(0, 0)), 1000.0);
  EXPECT_LT(std::sqrt(run.frames[19].online_covariance(0, 0)), 10.0);
  for (const FusionFrame& f : run.frames) {
    if (f.index != 20) EXPECT_NE(f.gap, GapKind::kTime) << "frame " << f.index;
  }
  const nlohmann::json gaps = gapsToJson(run.frames);
  ASSERT_EQ(gaps.size(), 1u) << gaps.dump();
  EXPECT_EQ(gaps[0]["kind"], "time");
}

// A real GeoTIFF of the fixture map's origin and resolution, 2 km away from the drive: a run
// with it gets no fix.
fs::path mapFarFromTheDrive(const ScratchDir& dir) {
  const SatelliteMap real = SatelliteMap::open(pipelineData().map);
  const fs::path far = dir / "far.tif";
  SatelliteMap::write(far, cv::Mat(600, 600, CV_8UC3, cv::Scalar(90, 120, 100)), *real.origin(),
                      real.metresPerPixel(), Eigen::Vector2d(2000.0, 2000.0));
  return far;
}

TEST(CrossViewFusion, WithoutMapCoverageItIsOdometryAlone) {
  ScratchDir dir;
  const fs::path far = mapFarFromTheDrive(dir);
  FusionConfig config = fixesEvery(5.0);
  config.gravity.enabled = false;
  config.odometry_check.enabled = false;
  const FusionRun run = runFusion(pipelineData().drive, far, config);
  std::size_t attempts = 0;
  for (const FusionFrame& f : run.frames) {
    if (!f.fix) continue;
    ++attempts;
    EXPECT_EQ(f.gap, GapKind::kMap);
    EXPECT_FALSE(f.fix->measured);
    EXPECT_NE(f.warning.find("does not cover"), std::string::npos) << f.warning;
  }
  EXPECT_GE(attempts, 2u);
  // Nothing but the initial prior and odometry (gravity and the accelerometers' check are off
  // here): the smoothed trajectory is the odometry chain.
  for (std::size_t i = 0; i < run.frames.size(); ++i) {
    EXPECT_LT((run.smoothed[i].translation() - run.frames[i].odometry_pose.translation()).norm(),
              1e-3)
        << "frame " << i;
  }
}

TEST(CrossViewFusion, TheAccelerometersCatchAnInjectedOdometryBurst) {
  ScratchDir dir;
  const fs::path far = mapFarFromTheDrive(dir);  // no fixes: only odometry and the accelerometers
  FusionConfig config = fixesEvery(5.0);
  config.gravity.enabled = false;
  const FusionRun clean = runFusion(pipelineData().drive, far, config);
  config.odometry_fault = OdometryFaultConfig{20, 7, 1.0};
  EXPECT_TRUE(config.odometry_fault.applies(26));
  EXPECT_FALSE(config.odometry_fault.applies(27));
  const FusionRun caught = runFusion(pipelineData().drive, far, config);
  config.odometry_check.enabled = false;
  const FusionRun absorbed = runFusion(pipelineData().drive, far, config);
  ASSERT_EQ(clean.frames.size(), caught.frames.size());
  const std::size_t last = clean.frames.size() - 1;
  for (std::size_t i = 0; i < clean.frames.size(); ++i) {
    const Pose3& a = clean.frames[i].odometry_pose;
    const Pose3& b = caught.frames[i].odometry_pose;
    // The odometry-only trajectory keeps the fault: after it, 7 x 1 m further forward.
    const Eigen::Vector3d ahead = a.linear().transpose() * (b.translation() - a.translation());
    const double expected = 1.0 * double(std::clamp<long>(long(i) - 19, 0, 7));
    EXPECT_NEAR(ahead.x(), expected, 0.3) << "frame " << i;  // along the heading of 20-26
    EXPECT_NEAR(ahead.head<2>().norm(), expected, 0.05) << "frame " << i;
    const bool burst = i >= 20 && i < 27;
    if (burst) {
      EXPECT_FALSE(caught.frames[i].odometry_check.consistent) << "frame " << i;
      EXPECT_NE(caught.frames[i].warning.find("accelerometers"), std::string::npos)
          << caught.frames[i].warning;
    }
  }
  // Caught, the fused trajectory ends near the clean run's; absorbed, it carries the 7 m. (The
  // fixture's sparse LiDAR leaves its odometry unsure along the road, so KITTI 02's 0.3 m per
  // frame is within its own doubt here; the unit test has that one.)
  const double caught_off =
      (caught.smoothed[last].translation() - clean.smoothed[last].translation()).norm();
  const double absorbed_off =
      (absorbed.smoothed[last].translation() - clean.smoothed[last].translation()).norm();
  EXPECT_LT(caught_off, 1.0);
  EXPECT_GT(absorbed_off, 6.5);
  const nlohmann::json report = odometryCheckToJson(caught.frames, nullptr);
  EXPECT_GE(report["rejected"].get<int>(), 7) << report.dump();
}

TEST(CrossViewFusion, GravityReadingsTheOdometrySpoilsAreGatedOut) {
  // The fixture is the start of KITTI 00, where the sparse test LiDAR under-tracks for the first
  // second and a half: the odometry's positions then show an acceleration the car does not
  // have, and the readings are 5-20 degrees off. The magnitude test misses some; the gate, with
  // the start fix's 0.5 degree tilt, must stop them all (the streak rule that lets one through
  // after a rejection is switched off here).
  FusionConfig config = fixesEvery(5.0);
  config.gravity.window_s = 1.0;
  config.smoother.max_consecutive_gravity_rejections = 1000;
  const FusionRun run = runFusion(pipelineData().drive, pipelineData().map, config);
  const auto sequence = Sequence::open(pipelineData().drive);
  const LocalEnuFrame enu(*SatelliteMap::open(pipelineData().map).origin());
  std::vector<Pose3> truth;
  for (const OxtsPacket& p : *sequence->oxts()) truth.push_back(enu.poseOf(p));
  const nlohmann::json gravity = gravityToJson(run.frames, &truth);
  EXPECT_EQ(gravity["readings"], 4) << gravity.dump();  // frames 10, 19, 28, 37
  ASSERT_GE(gravity["rejected_by_gate"].get<int>(), 1) << gravity.dump();
  EXPECT_GT(gravity["rejected_tilt_error_deg"]["median"].get<double>(), 5.0) << gravity.dump();
  if (gravity["accepted"].get<int>() > 0) {
    EXPECT_LT(gravity["tilt_error_deg"]["max"].get<double>(), 3.0) << gravity.dump();
  }
  for (const FusionFrame& f : run.frames) {
    if (f.gravity && f.gravity->accepted) {  // a measurement makes a keyframe, gated or not
      EXPECT_TRUE(f.keyframe) << "frame " << f.index;
    }
  }
  // The fused tilt stays within the start fix's few tenths of a degree of the truth.
  for (std::size_t i = 0; i < run.smoothed.size(); ++i) {
    const double tilt =
        angleBetween(upInBody(run.smoothed[i].linear()), upInBody(truth[i].linear()));
    EXPECT_LT(tilt * 180.0 / M_PI, 2.0) << "frame " << i;
  }
}

TEST(CrossViewFusion, TheTerrainModelHoldsTheHeight) {
  const ElevationMap dem = ElevationMap::open(pipelineData().dem);
  const auto sequence = Sequence::open(pipelineData().drive);
  const LocalEnuFrame enu(*SatelliteMap::open(pipelineData().map).origin());
  std::vector<Pose3> truth;
  for (const OxtsPacket& p : *sequence->oxts()) truth.push_back(enu.poseOf(p));
  // The simulator's DEM is its terrain (plus a 0.1 m error) and its rig is KITTI's: the true
  // vehicle sits body_height_m above it.
  FusionConfig config = fixesEvery(5.0);
  config.elevation.interval_m = 5.0;
  std::vector<double> above;
  for (const Pose3& t : truth)
    above.push_back(t.translation().z() - *dem.heightAt(t.translation().head<2>()));
  std::nth_element(above.begin(), above.begin() + long(above.size() / 2), above.end());
  EXPECT_NEAR(above[above.size() / 2], config.elevation.body_height_m, 0.2);

  const FusionRun run = runFusion(pipelineData().drive, pipelineData().map, config, &dem);
  const nlohmann::json height = heightToJson(run.frames, &truth, config.elevation.body_height_m);
  EXPECT_GE(height["accepted"].get<int>(), 4) << height.dump();
  EXPECT_EQ(height["no_data"], 0);
  EXPECT_LT(height["residual_m"]["rmse"].get<double>(), 0.3) << height.dump();
  for (std::size_t i = 0; i < run.smoothed.size(); ++i) {
    EXPECT_LT(std::abs(run.smoothed[i].translation().z() - truth[i].translation().z()), 0.6)
        << "frame " << i;
  }
  // A DEM of another origin is refused.
  ScratchDir dir;
  const GeodeticPoint elsewhere{dem.origin().lat + 0.01, dem.origin().lon, dem.origin().alt};
  ElevationMap::write(dir / "dem.tif", cv::Mat(10, 10, CV_32F, cv::Scalar(100.0)), elsewhere, 1.0,
                      Eigen::Vector2d::Zero());
  const ElevationMap other = ElevationMap::open(dir / "dem.tif");
  try {
    runFusion(pipelineData().drive, pipelineData().map, config, &other);
    ADD_FAILURE() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("origin"), std::string::npos) << e.what();
  }
}

TEST(CrossViewFusion, ImageryWithNoDataGivesNoFixesThere) {
  ScratchDir dir;
  // The drive's own map, all black: the imagery has a hole where the drive is.
  const SatelliteMap real = SatelliteMap::open(pipelineData().map);
  cv::Mat image = real.image();
  image.setTo(cv::Scalar(0, 0, 0));
  const fs::path holed = dir / "holed.tif";
  SatelliteMap::write(holed, image, *real.origin(), real.metresPerPixel(), real.topLeft());
  const FusionRun run = runFusion(pipelineData().drive, holed, fixesEvery(5.0));
  std::size_t attempts = 0;
  for (const FusionFrame& f : run.frames) {
    if (!f.fix) continue;
    ++attempts;
    EXPECT_EQ(f.gap, GapKind::kMap);
    EXPECT_NE(f.warning.find("has no data"), std::string::npos) << f.warning;
  }
  EXPECT_GE(attempts, 2u);
}

TEST(CrossViewFusion, RefusesAModelWithoutCovarianceHead) {
  ScratchDir dir;
  PidlocConfig plain = loadPidlocConfig(PIDLOC_SOURCE_DIR "/configs/pidloc_cpu.yaml");
  PidlocLocalizer localizer(plain);
  const auto sequence = Sequence::open(pipelineData().drive);
  const SatelliteMap map = SatelliteMap::open(pipelineData().map);
  EXPECT_THROW(CrossViewFusion(FusionConfig{}, *sequence, map, localizer, Pose3::Identity()),
               DataError);
}

TEST(MapPlot, DrawsTracksOverTheSatelliteImage) {
  ScratchDir dir;
  const SatelliteMap map = SatelliteMap::open(pipelineData().map);
  const Eigen::Vector2d c = 0.5 * (map.topLeft() + map.bottomRight());
  MapTrack track{
      "line", {c - Eigen::Vector2d(20, 0), c + Eigen::Vector2d(20, 5)}, cv::Scalar(0, 0, 255), 3};
  writeTrajectoriesOverMap(dir / "map.png", map, {track}, {}, "test", 400);
  const cv::Mat image = cv::imread((dir / "map.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_LE(std::max(image.cols, image.rows), 400);
  // Wider than tall, like the 40 m x 5 m track plus equal margins.
  EXPECT_GT(image.cols, image.rows);
  // The map shows through (not the grey of "outside the map") and the red track is drawn.
  const cv::Vec3b centre_pixel = image.at<cv::Vec3b>(image.rows / 2 - 20, image.cols / 2);
  EXPECT_NE(centre_pixel, cv::Vec3b(128, 128, 128));
  cv::Mat red;
  cv::inRange(image, cv::Scalar(0, 0, 200), cv::Scalar(60, 60, 255), red);
  EXPECT_GT(cv::countNonZero(red), 50);
  EXPECT_THROW(writeTrajectoriesOverMap(dir / "none.png", map, {}, {}, "empty"),
               std::invalid_argument);
}

// Each marker class is drawn in its own colour where its points are: moving one class's marker
// from the left of the track to the right (same legend in both pictures) moves its pixels, and
// the other class stays where it was.
TEST(MapPlot, DrawsEachMarkerClassInItsColourAtItsPoints) {
  ScratchDir dir;
  const SatelliteMap map = SatelliteMap::open(pipelineData().map);
  const Eigen::Vector2d c = 0.5 * (map.topLeft() + map.bottomRight());
  const MapTrack track{
      "line", {c - Eigen::Vector2d(30, 0), c + Eigen::Vector2d(30, 0)}, cv::Scalar(0, 0, 255), 2};
  const cv::Scalar accepted(255, 255, 0), rejected(255, 0, 255);
  const Eigen::Vector2d left = c - Eigen::Vector2d(20, 0), right = c + Eigen::Vector2d(20, 0);
  auto draw = [&](const std::string& name, const Eigen::Vector2d& moving) {
    writeTrajectoriesOverMap(dir / name, map, {track},
                             {{"accepted", {moving}, accepted}, {"rejected", {c}, rejected}},
                             "markers", 600);
    const cv::Mat image = cv::imread((dir / name).string(), cv::IMREAD_COLOR);
    EXPECT_FALSE(image.empty());
    return image;
  };
  const cv::Mat at_left = draw("left.png", left), at_right = draw("right.png", right);
  ASSERT_EQ(at_left.size(), at_right.size());
  // Where the two pictures differ, the one with the marker there is nearer its colour.
  cv::Mat difference, changed;
  cv::absdiff(at_left, at_right, difference);
  cv::cvtColor(difference, difference, cv::COLOR_BGR2GRAY);
  cv::threshold(difference, changed, 30, 255, cv::THRESH_BINARY);
  auto nearness = [&](const cv::Mat& image, bool left_half) {  // mean distance to the colour
    double sum = 0.0;
    int count = 0;
    for (int r = 0; r < image.rows; ++r) {
      for (int col = left_half ? 0 : image.cols / 2;
           col < (left_half ? image.cols / 2 : image.cols); ++col) {
        if (!changed.at<std::uint8_t>(r, col)) continue;
        const cv::Vec3b p = image.at<cv::Vec3b>(r, col);
        sum += cv::norm(cv::Vec3d(p[0], p[1], p[2]) -
                        cv::Vec3d(accepted[0], accepted[1], accepted[2]));
        ++count;
      }
    }
    EXPECT_GT(count, 5) << (left_half ? "left" : "right") << " half: nothing changed";
    return count > 0 ? sum / count : 0.0;
  };
  EXPECT_LT(nearness(at_left, true), nearness(at_right, true) - 50.0);
  EXPECT_LT(nearness(at_right, false), nearness(at_left, false) - 50.0);
  // The other class did not move: nothing changed around the centre, where it is drawn.
  const cv::Rect centre(at_left.cols / 2 - 8, at_left.rows / 2 - 8, 16, 16);
  EXPECT_EQ(cv::countNonZero(changed(centre)), 0);
  cv::Mat magenta;
  cv::inRange(at_left(centre), cv::Scalar(150, 0, 150), cv::Scalar(255, 110, 255), magenta);
  EXPECT_GT(cv::countNonZero(magenta), 3);
}

}  // namespace
}  // namespace pidloc
