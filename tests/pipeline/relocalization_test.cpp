// Relocalization (pipeline/relocalization.h): when lock counts as lost, the shape of a search's
// covariance, and the fusion loop with the shipped tracker and wide model from a kidnapped start.
#include "pidloc/pipeline/relocalization.h"

#include <gtest/gtest.h>

#include <limits>

#include "pidloc/factors/chi_square.h"
#include "pidloc/io/geodesy.h"
#include "pidloc/pipeline/cross_view_fusion.h"
#include "pidloc/pipeline/run_report.h"
#include "tests/pipeline/pipeline_test_support.h"

namespace pidloc {
namespace {
constexpr double kDegree = M_PI / 180.0;
using testing::pipelineData;

Matrix6d covarianceOf(double sigma_x, double sigma_y, double sigma_yaw_deg) {
  Vector6d sigma;
  sigma << sigma_x, sigma_y, 0.1, 0.01, 0.01, sigma_yaw_deg * kDegree;
  return sigma.cwiseAbs2().asDiagonal();
}

TEST(LockMonitor, LostWhenThePredictionIsBeyondTheCaptureRange) {
  const RelocalizationConfig config;  // 2.5 m, 2.5 deg
  const LockMonitor lock(config);
  EXPECT_FALSE(lock.beyondCapture(covarianceOf(2.0, 2.0, 2.0)));
  const auto wide = lock.beyondCapture(covarianceOf(1.0, 3.0, 1.0));
  ASSERT_TRUE(wide);
  EXPECT_NE(wide->find("3.0 m"), std::string::npos) << *wide;
  const auto turned = lock.beyondCapture(covarianceOf(1.0, 1.0, 3.0));
  ASSERT_TRUE(turned);
  EXPECT_NE(turned->find("yaw"), std::string::npos) << *turned;

  // The largest spread counts, whatever its direction: 2.2 m along x and y each, fully
  // correlated, is 3.1 m along the diagonal.
  Matrix6d diagonal = covarianceOf(2.2, 2.2, 1.0);
  diagonal(0, 1) = diagonal(1, 0) = 2.2 * 2.2;
  EXPECT_TRUE(lock.beyondCapture(diagonal));
}

TEST(LockMonitor, LostAfterEnoughFixesInARowFailTheGate) {
  RelocalizationConfig config;
  config.lost_after_rejections = 3;
  LockMonitor lock(config);
  EXPECT_FALSE(lock.afterFix(false));
  EXPECT_FALSE(lock.afterFix(false));
  EXPECT_FALSE(lock.afterFix(true));  // an accepted fix ends the streak
  EXPECT_FALSE(lock.afterFix(false));
  EXPECT_FALSE(lock.afterFix(false));
  EXPECT_FALSE(lock.lost());
  const auto lost = lock.afterFix(false);
  ASSERT_TRUE(lost);
  EXPECT_NE(lost->find("3 fixes in a row"), std::string::npos) << *lost;
  EXPECT_TRUE(lock.lost());
}

// A window sure of itself after a recovery, but wrong: three fixes 0.1-0.3 m from the truth,
// each about 5.6 m from the window's prediction, all on the same side.
TEST(LockMonitor, FixesThatFailTheGateButAgreeReanchorTheWindow) {
  RelocalizationConfig config;
  ASSERT_EQ(config.lost_after_rejections, 3);
  const auto fix = [](double x, double y, double yaw_deg) {
    FixOffset f;
    f.offset = Eigen::Vector3d(x, y, yaw_deg * M_PI / 180.0);
    f.covariance =
        Eigen::Vector3d(0.5 * 0.5, 0.6 * 0.6, std::pow(1.0 * M_PI / 180.0, 2)).asDiagonal();
    return f;
  };
  const FixOffset first = fix(-1.3, 5.4, 0.4), second = fix(-1.8, 5.5, 0.0),
                  third = fix(-2.2, 5.3, -0.3);
  LockMonitor lock(config);
  EXPECT_FALSE(lock.reanchors(first, true, 0.99));  // one failure proves nothing
  EXPECT_FALSE(lock.afterFix(false, first));
  EXPECT_FALSE(lock.reanchors(second, true, 0.99));  // nor do two: lock would not be lost yet
  EXPECT_FALSE(lock.afterFix(false, second));
  EXPECT_FALSE(lock.reanchors(third, false, 0.99));  // a fix that passes the gate needs nothing
  const auto why = lock.reanchors(third, true, 0.99);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("3 fixes in a row"), std::string::npos) << *why;
  EXPECT_NE(why->find("re-anchored"), std::string::npos) << *why;
  // Re-anchored, the fix passes the window's gate and the streak ends with lock kept.
  EXPECT_FALSE(lock.afterFix(true, third));
  EXPECT_FALSE(lock.lost());
  EXPECT_FALSE(lock.reanchors(third, true, 0.99));

  // A third fix on the other side of the window: the fixes disagree, and lock is lost.
  EXPECT_FALSE(lock.afterFix(false, first));
  EXPECT_FALSE(lock.afterFix(false, second));
  const FixOffset other_side = fix(3.0, -4.0, 0.0);
  EXPECT_FALSE(lock.reanchors(other_side, true, 0.99));
  EXPECT_TRUE(lock.afterFix(false, other_side));
  EXPECT_TRUE(lock.lost());
  EXPECT_FALSE(lock.reanchors(third, true, 0.99));  // nothing re-anchors a window while lost

  // Agreement is weighed with the fixes' own covariances: 1 m apart is agreement at 0.5 m
  // sigmas, and not at 0.05 m.
  LockMonitor sharp(config);
  FixOffset a = fix(0.0, 6.0, 0.0), b = fix(1.0, 6.0, 0.0);
  sharp.afterFix(false, a);
  sharp.afterFix(false, a);
  EXPECT_TRUE(sharp.reanchors(b, true, 0.99));
  a.covariance = b.covariance = Eigen::Matrix3d::Identity() * 0.05 * 0.05;
  LockMonitor sharper(config);
  sharper.afterFix(false, a);
  sharper.afterFix(false, a);
  EXPECT_FALSE(sharper.reanchors(b, true, 0.99));

  config.reanchor = false;  // switched off: lock is lost after the streak
  LockMonitor off(config);
  off.afterFix(false, first);
  off.afterFix(false, second);
  EXPECT_FALSE(off.reanchors(third, true, 0.99));
}

TEST(LockMonitor, AWindowTheGateDisprovedIsTakenToBeAtLeastTheTrackersRangeUnsure) {
  RelocalizationConfig config;  // capture 2.5 m: the tracker's range is 5 m
  const Eigen::Matrix2d sure = Eigen::Vector2d(0.5, 0.04).asDiagonal();
  LockMonitor gated(config);
  EXPECT_TRUE(gated.doubtForSearches(sure).isApprox(sure));  // with lock: its own
  for (int i = 0; i < config.lost_after_rejections; ++i) gated.afterFix(false);
  ASSERT_TRUE(gated.windowDisproved());
  const Eigen::Matrix2d doubt = gated.doubtForSearches(sure);
  EXPECT_NEAR(doubt(0, 0), 25.0, 1e-9);
  EXPECT_NEAR(doubt(1, 1), 25.0, 1e-9);
  const Eigen::Matrix2d wide = Eigen::Vector2d(100.0, 1.0).asDiagonal();
  EXPECT_NEAR(gated.doubtForSearches(wide)(0, 0), 100.0, 1e-9);  // a wider one stays as it is
  // Weighed against the window's doubt, a correction 8 m across the road is a look-alike;
  // against a disproved window's, it is not.
  const Pose2 east{0.0, 0.0, 0.0};
  EXPECT_GT(lookalikeLogOdds(config, east, sure, {0.0, 8.0, 0.0}), 0.0);
  EXPECT_LT(lookalikeLogOdds(config, east, doubt, {0.0, 8.0, 0.0}), 0.0);

  // Lost because the doubt grew past the capture range: the window's covariance stands.
  LockMonitor wide_lost(config);
  Matrix6d covariance = Matrix6d::Identity() * 1e-4;
  covariance(0, 0) = 16.0;
  ASSERT_TRUE(wide_lost.beforeFix(covariance));
  EXPECT_FALSE(wide_lost.windowDisproved());
  EXPECT_TRUE(wide_lost.doubtForSearches(sure).isApprox(sure));

  // Found again: the window is believed again.
  Matrix6d inside = Matrix6d::Identity() * 1e-4;
  for (int i = 0; i < config.agree_searches; ++i) gated.afterSearch(true, inside);
  EXPECT_FALSE(gated.lost());
  EXPECT_FALSE(gated.windowDisproved());
  EXPECT_TRUE(gated.doubtForSearches(sure).isApprox(sure));
}

TEST(LockMonitor, FoundAgainAfterEnoughSearchesInARowInsideTheCaptureRange) {
  RelocalizationConfig config;
  config.agree_searches = 3;
  config.lost_after_rejections = 3;
  LockMonitor lock(config);
  ASSERT_TRUE(lock.beforeFix(covarianceOf(20.0, 20.0, 10.0)));  // a kidnapped start
  EXPECT_TRUE(lock.lost());
  const Matrix6d inside = covarianceOf(2.0, 2.0, 2.0), outside = covarianceOf(2.0, 6.0, 2.0);
  EXPECT_FALSE(lock.afterSearch(true, inside));
  EXPECT_FALSE(lock.afterSearch(false, inside));  // a rejected search ends the streak
  EXPECT_FALSE(lock.afterSearch(true, inside));
  EXPECT_FALSE(lock.afterSearch(true, inside));
  EXPECT_FALSE(lock.afterSearch(true, outside));  // agreed, but the window is still too wide
  EXPECT_TRUE(lock.lost());
  const auto found = lock.afterSearch(true, inside);
  ASSERT_TRUE(found);
  EXPECT_NE(found->find("4 searches in a row"), std::string::npos) << *found;
  EXPECT_FALSE(lock.lost());
  // The tracker's rejection streak starts again from nothing.
  EXPECT_FALSE(lock.afterFix(false));
  EXPECT_FALSE(lock.afterFix(false));
  EXPECT_TRUE(lock.afterFix(false));
  // With lock, a prediction inside the capture range keeps it.
  LockMonitor fresh(config);
  EXPECT_FALSE(fresh.beforeFix(inside));
  EXPECT_FALSE(fresh.lost());
}

TEST(LockMonitor, ASearchConfirmsThePredictionWithinTheTrackersRange) {
  RelocalizationConfig config;
  config.capture_sigma_xy_m = 2.5;     // the tracker is trained within +-5 m ...
  config.capture_sigma_yaw_deg = 2.5;  // ... and +-5 deg
  const LockMonitor lock(config);
  const Pose2 predicted{10.0, 20.0, 0.5};
  EXPECT_TRUE(lock.confirms({13.0, 24.0, 0.5 + 4.9 * kDegree}, predicted));
  EXPECT_FALSE(lock.confirms({13.0, 24.1, 0.5}, predicted));  // 5.08 m away
  EXPECT_FALSE(lock.confirms({10.0, 20.0, 0.5 - 5.1 * kDegree}, predicted));
  EXPECT_TRUE(lock.confirms({10.0, 20.0, 0.5 + 2 * M_PI}, predicted));  // yaw wraps
}

TEST(SearchCovariance, IsNarrowAcrossTheHeadingAndWideAlongIt) {
  RelocalizationConfig config;
  config.search_sigma_cross_m = 2.0;
  config.search_sigma_along_m = 10.0;
  config.search_sigma_along_unobserved_m = 500.0;
  config.search_sigma_yaw_deg = 4.0;
  const Eigen::Matrix3d north = searchCovariance(config, M_PI / 2, true);  // heading north
  EXPECT_NEAR(north(0, 0), 4.0, 1e-9);                                     // across: east
  EXPECT_NEAR(north(1, 1), 100.0, 1e-9);                                   // along: north
  EXPECT_NEAR(north(0, 1), 0.0, 1e-9);
  EXPECT_NEAR(north(2, 2), std::pow(4.0 * kDegree, 2), 1e-12);
  const Eigen::Matrix3d diagonal = searchCovariance(config, M_PI / 4, true);
  const Eigen::Vector2d along(std::sqrt(0.5), std::sqrt(0.5)),
      across(-std::sqrt(0.5), std::sqrt(0.5));
  EXPECT_NEAR(along.dot(diagonal.topLeftCorner<2, 2>() * along), 100.0, 1e-9);
  EXPECT_NEAR(across.dot(diagonal.topLeftCorner<2, 2>() * across), 4.0, 1e-9);
  const Eigen::Matrix3d unobserved = searchCovariance(config, M_PI / 4, false);
  EXPECT_NEAR(along.dot(unobserved.topLeftCorner<2, 2>() * along), 500.0 * 500.0, 1e-6);
  EXPECT_NEAR(across.dot(unobserved.topLeftCorner<2, 2>() * across), 4.0, 1e-9);
}

// The look-alike test weighs a search's offset across the road against the window's own doubt
// there (the cases of relocalization.h, with the shipped mixture).
TEST(Lookalike, WeighsTheOffsetAcrossTheRoadAgainstTheWindowsDoubt) {
  const RelocalizationConfig config;          // 0.96 m core, 9.85 m look-alike, weight 0.17
  const Pose2 north{100.0, 200.0, M_PI / 2};  // heading north: across the road is x
  const auto odds = [&](double across, double along, double sigma_x, double sigma_y) {
    const Eigen::Matrix2d p = Eigen::Vector2d(sigma_x * sigma_x, sigma_y * sigma_y).asDiagonal();
    return lookalikeLogOdds(config, north, p, {north.x - across, north.y + along, north.yaw});
  };
  EXPECT_GT(odds(11.0, 0.0, 2.8, 1.5), 0.0);    // 11 m from a window 2.8 m sure across
  EXPECT_LT(odds(0.8, 0.0, 2.8, 1.5), 0.0);     // a good search from the same window
  EXPECT_LT(odds(15.0, 0.0, 20.0, 20.0), 0.0);  // a kidnapped start, 20 m unsure
  EXPECT_LT(odds(14.0, 0.0, 6.5, 1.0), 0.0);    // at a bend, 6.5 m unsure across the new road
  EXPECT_LT(odds(0.5, 25.0, 2.8, 1.5), 0.0);    // along the road the search says nothing
  // The same offset is less of a look-alike the wider the window.
  EXPECT_GT(odds(8.0, 0.0, 1.0, 1.0), odds(8.0, 0.0, 4.0, 1.0));
  // Rotating the window's covariance with the heading: across is y when heading east.
  const Pose2 east{0.0, 0.0, 0.0};
  const Eigen::Matrix2d p = Eigen::Vector2d(400.0, 2.8 * 2.8).asDiagonal();
  EXPECT_GT(lookalikeLogOdds(config, east, p, {0.0, 11.0, 0.0}), 0.0);
  EXPECT_LT(lookalikeLogOdds(config, east, p, {11.0, 0.0, 0.0}), 0.0);
  RelocalizationConfig off = config;
  off.lookalike_weight = 0.0;
  EXPECT_EQ(
      lookalikeLogOdds(off, north, Eigen::Matrix2d::Identity(), {north.x - 50.0, north.y, 0.0}),
      -std::numeric_limits<double>::infinity());
}

TEST(ProbeStarts, AreSpreadAlongTheHeadingAroundThePrediction) {
  RelocalizationConfig config;
  config.probes = 3;
  config.probe_spacing_m = 10.0;
  const Pose2 prediction{100.0, 50.0, M_PI / 2};  // heading north
  const std::vector<Pose2> starts = probeStarts(config, prediction);
  ASSERT_EQ(starts.size(), 3u);
  EXPECT_NEAR(starts[0].x, 100.0, 1e-9);
  EXPECT_NEAR(starts[0].y, 40.0, 1e-9);
  EXPECT_NEAR(starts[1].y, 50.0, 1e-9);
  EXPECT_NEAR(starts[2].y, 60.0, 1e-9);
  for (const Pose2& s : starts) EXPECT_EQ(s.yaw, prediction.yaw);
  config.probes = 1;
  ASSERT_EQ(probeStarts(config, prediction).size(), 1u);
  EXPECT_NEAR(probeStarts(config, prediction)[0].y, 50.0, 1e-9);
}

TEST(CombineProbes, PlacesTheCarAlongTheRoadOnlyWhereTheProbesAgree) {
  RelocalizationConfig config;
  config.agree_probes = 2;
  config.agree_along_m = 4.0;
  const Pose2 prediction{0.0, 0.0, M_PI / 2};  // heading north: along = +y, across = -x
  // Three probes that started 10 m apart along the road ended within 3 m of each other, 6 m
  // ahead and 1.5 m to the right (east) of the prediction: observed along the road.
  const SearchFix agreed = combineProbes(
      config, prediction,
      {{1.4, 5.0, M_PI / 2 + 0.01}, {1.5, 6.0, M_PI / 2}, {1.6, 7.0, M_PI / 2 - 0.01}});
  EXPECT_TRUE(agreed.along_observed);
  EXPECT_EQ(agreed.agreeing, 3);
  EXPECT_NEAR(agreed.along_spread_m, 2.0, 1e-9);
  EXPECT_NEAR(agreed.pose.x, 1.5, 1e-9);
  EXPECT_NEAR(agreed.pose.y, 6.0, 1e-9);
  EXPECT_NEAR(agreed.pose.yaw, M_PI / 2, 1e-9);
  EXPECT_NEAR(agreed.covariance(1, 1), std::pow(config.search_sigma_along_m, 2), 1e-9);

  // The probes kept their spacing (each echoed its start): across the road they still agree,
  // so the fix moves across it, but along it the fix stays at the prediction and says nothing.
  const SearchFix echoed = combineProbes(
      config, prediction, {{1.0, -12.0, M_PI / 2}, {2.0, 1.0, M_PI / 2}, {1.5, 13.0, M_PI / 2}});
  EXPECT_FALSE(echoed.along_observed);
  EXPECT_EQ(echoed.agreeing, 1);
  EXPECT_NEAR(echoed.along_spread_m, 25.0, 1e-9);
  EXPECT_NEAR(echoed.pose.x, 1.5, 1e-9);  // the median across
  EXPECT_NEAR(echoed.pose.y, 0.0, 1e-9);
  EXPECT_NEAR(echoed.covariance(1, 1), std::pow(config.search_sigma_along_unobserved_m, 2), 1e-6);

  // Two of three agree: their mean along the road; the outlier does not pull it.
  const SearchFix two = combineProbes(
      config, prediction, {{0.0, -20.0, M_PI / 2}, {0.0, 3.0, M_PI / 2}, {0.0, 5.0, M_PI / 2}});
  EXPECT_TRUE(two.along_observed);
  EXPECT_EQ(two.agreeing, 2);
  EXPECT_NEAR(two.pose.y, 4.0, 1e-9);

  // One probe alone never places the car along the road.
  const SearchFix single = combineProbes(config, prediction, {{0.0, 3.0, M_PI / 2}});
  EXPECT_FALSE(single.along_observed);
  EXPECT_NEAR(single.pose.y, 0.0, 1e-9);
  EXPECT_THROW(combineProbes(config, prediction, {}), std::invalid_argument);
}

struct KidnappedRun {
  std::vector<FusionFrame> frames;
  std::vector<Pose3> truth;
};

// The fixture drive with `pidloc run`'s default tracker and wide model, from a start 15 m and 8 deg
// off that says so (sigma 20 m / 10 deg), a fix every 2 m.
KidnappedRun runKidnapped(bool relocalization) {
  const auto sequence = Sequence::open(pipelineData().drive);
  const SatelliteMap map = SatelliteMap::open(pipelineData().map);
  const PidlocLocalizer tracker = PidlocLocalizer::load(PIDLOC_DEFAULT_MODEL);
  const PidlocLocalizer wide = PidlocLocalizer::load(PIDLOC_DEFAULT_RELOCALIZATION_MODEL);
  FusionConfig config;
  config.localization.interval_m = 2.0;
  config.initial_fix.error_x_m = 12.0;
  config.initial_fix.error_y_m = -9.0;
  config.initial_fix.error_yaw_deg = 8.0;
  config.initial_fix.sigma_xy_m = 20.0;
  config.initial_fix.sigma_yaw_deg = 10.0;
  config.relocalization.enabled = relocalization;
  config.relocalization.probes = 3;  // the probes' consensus is exercised as well
  const LocalEnuFrame enu(*map.origin());
  KidnappedRun run;
  for (const OxtsPacket& packet : *sequence->oxts()) run.truth.push_back(enu.poseOf(packet));
  CrossViewFusion fusion(config, *sequence, map, tracker,
                         initialFixPose(run.truth.front(), config.initial_fix),
                         twistOf(sequence->oxts()->front()), nullptr, &wide);
  while (!fusion.done()) run.frames.push_back(fusion.step());
  return run;
}

TEST(CrossViewFusion, AKidnappedStartIsSearchedForWithTheWideModel) {
  const KidnappedRun run = runKidnapped(true);
  ASSERT_FALSE(run.frames.empty());
  const FusionFrame& first = run.frames.front();
  ASSERT_EQ(first.lock_events.size(), 1u);
  EXPECT_EQ(first.lock_events[0].kind, LockEvent::Kind::kLost);
  EXPECT_NE(first.lock_events[0].reason.find("capture range"), std::string::npos);

  // While lost there are searches and no tracker fixes; each search is three probes of two
  // passes whose consensus went to the window's gate; once found, the tracker's fixes come back.
  bool lost = false;
  std::size_t searches = 0, along_observed = 0, overrules = 0, recoveries = 0;
  for (const FusionFrame& f : run.frames) {
    for (const LockEvent& e : f.lock_events) {
      if (e.kind == LockEvent::Kind::kRecovered) ++recoveries;
    }
    if (f.search) {
      EXPECT_FALSE(f.fix) << "frame " << f.index;
      ASSERT_EQ(f.search->probes.size(), 3u) << "frame " << f.index;
      if (f.search->found) {
        ++searches;
        along_observed += f.search->found->along_observed;
        // Every search is weighed in the hypothesis grid; where the grid overruled the window, it
        // was sure and the window's prediction failed its gate against it.
        ASSERT_TRUE(f.search->grid) << "frame " << f.index;
        EXPECT_GT(f.search->grid->mass, 0.0);
        EXPECT_LE(f.search->grid->mass, 1.0 + 1e-9);
        if (f.search->overruled) {
          ++overrules;
          EXPECT_GE(f.search->grid->mass, HypothesisGridConfig{}.confidence);
          EXPECT_FALSE(f.search->grid->at_edge);
          EXPECT_GT(f.search->grid_mahalanobis_squared,
                    chiSquareQuantile(3, HypothesisGridConfig{}.overrule_gate_confidence));
        }
        EXPECT_EQ(f.search->decision == GateDecision::kNone,
                  f.search->lookalike() && !f.search->overruled)
            << "frame " << f.index;
        for (const SearchProbe& p : f.search->probes) EXPECT_LE(p.passes.size(), 2u);
        // Where the probes did not agree along the road, the search does not move the car along it.
        const Pose2& start = f.search->start;
        const Eigen::Vector2d along(std::cos(start.yaw), std::sin(start.yaw));
        if (!f.search->found->along_observed) {
          EXPECT_NEAR(along.dot(f.search->found->pose.translation() - start.translation()), 0.0,
                      1e-9)
              << "frame " << f.index;
        }
      } else {  // no probe completed (their tiles off the map, say): nothing for the window
        EXPECT_NE(f.gap, GapKind::kNone) << "frame " << f.index;
        EXPECT_EQ(f.search->decision, GateDecision::kNone) << "frame " << f.index;
      }
    }
    if (f.fix) {
      EXPECT_FALSE(lost) << "a tracker fix while lost, frame " << f.index;
    }
    lost = f.lost;
  }
  EXPECT_GE(searches, 3u);
  const nlohmann::json report = relocalizationToJson(run.frames, run.truth, {});
  EXPECT_EQ(report["losses"].size(), 1u);
  EXPECT_EQ(report["recoveries"].size(), recoveries);
  EXPECT_EQ(report["searches"], searches);
  EXPECT_EQ(report["searches_along_observed"], along_observed);
  EXPECT_EQ(report["grid_overrules"].size(), overrules);

  // Relocalization off: the tracker's fixes from the first frame on, and nothing else.
  const KidnappedRun tracker_only = runKidnapped(false);
  for (const FusionFrame& f : tracker_only.frames) {
    EXPECT_FALSE(f.search);
    EXPECT_TRUE(f.lock_events.empty());
  }
  EXPECT_TRUE(tracker_only.frames.front().fix);
}

}  // namespace
}  // namespace pidloc
