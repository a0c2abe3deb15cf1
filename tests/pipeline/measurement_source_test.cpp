// A measurement type of the user's own, added to `pidloc run`'s loop without touching it: a
// surveyed x-y position (a factor type of its own, two-dimensional) every few frames, handed to
// CrossViewFusion::addSource(). The loop gates it, fuses it, gives its decisions back and reports
// it beside the shipped sources.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "pidloc/factors/unary_pose_factor.h"
#include "pidloc/io/geodesy.h"
#include "pidloc/pipeline/cross_view_fusion.h"
#include "pidloc/pipeline/run_report.h"
#include "tests/pipeline/pipeline_test_support.h"

namespace pidloc {
namespace {
using testing::pipelineData;

// e(x) = p_xy - surveyed, H = [I 0] on the translation (pidloc's tangent perturbs it in the map
// frame).
class SurveyedPositionFactor final : public UnaryPoseFactor<SurveyedPositionFactor, 2> {
 public:
  SurveyedPositionFactor(const Eigen::Vector2d& surveyed, double sigma_m)
      : UnaryPoseFactor(RobustNoise<2>(GaussianNoise<2>::fromSigmas(Error(sigma_m, sigma_m)),
                                       MEstimator::huber())),
        surveyed_(surveyed) {}
  Error error(const Pose3& x, Jacobian* H = nullptr) const {
    if (H) *H = Jacobian::Identity();
    return x.translation().head<2>() - surveyed_;
  }

 private:
  Eigen::Vector2d surveyed_;
};

// What the toy source saw, kept by the test (the fusion owns the source).
struct SurveyBook {
  int measured = 0, decided = 0, accepted = 0;
};

// The toy source: the true x-y position every `every` frames, 0.2 m sure.
class SurveyedPositionSource final : public MeasurementSource {
 public:
  SurveyedPositionSource(std::vector<Pose3> truth, std::size_t every, SurveyBook* book)
      : truth_(std::move(truth)), every_(every), book_(*book) {}

  SourceOutput measure(const SourceFrame& frame) override {
    SourceOutput out;
    if (frame.index % every_ != every_ - 1) return out;
    out.measurements.emplace_back(
        Key(frame.index),
        std::make_unique<SurveyedPositionFactor>(truth_[frame.index].translation().head<2>(), 0.2),
        GatePolicy{"surveyed", 0.999, 3});
    ++book_.measured;
    return out;
  }
  void decided(const std::vector<UnaryDecision>& decisions, const WindowAfter&) override {
    for (const UnaryDecision& d : decisions) {
      ++book_.decided;
      book_.accepted += d.decision == GateDecision::kAccepted;
      EXPECT_EQ(d.stream, "surveyed");
    }
  }

 private:
  std::vector<Pose3> truth_;
  std::size_t every_;
  SurveyBook& book_;
};

struct ToyRun {
  std::vector<FusionFrame> frames;
  std::vector<Pose3> truth;
};

// The fixture drive from a start 3 m off, with the tracker's fixes far apart (only the first
// frame's), with or without the toy source.
ToyRun run(std::unique_ptr<MeasurementSource> toy) {
  const auto sequence = Sequence::open(pipelineData().drive);
  const SatelliteMap map = SatelliteMap::open(pipelineData().map);
  const PidlocLocalizer tracker = PidlocLocalizer::load(pipelineData().model);
  const LocalEnuFrame enu(*map.origin());
  ToyRun r;
  for (const OxtsPacket& p : *sequence->oxts()) r.truth.push_back(enu.poseOf(p));
  FusionConfig config;
  config.localization.interval_m = 1e6;
  config.initial_fix.error_x_m = 3.0;
  config.initial_fix.error_y_m = 0.0;
  config.initial_fix.sigma_xy_m = 5.0;
  CrossViewFusion fusion(config, *sequence, map, tracker,
                         initialFixPose(r.truth.front(), config.initial_fix),
                         twistOf(sequence->oxts()->front()));
  if (toy) fusion.addSource(std::move(toy));
  while (!fusion.done()) r.frames.push_back(fusion.step());
  return r;
}

double finalError(const ToyRun& r) {
  return (r.frames.back().online_pose.translation() - r.truth[r.frames.size() - 1].translation())
      .head<2>()
      .norm();
}

TEST(MeasurementSource, AUsersOwnSourceIsGatedFusedAndReportedWithoutTouchingTheLoop) {
  const ToyRun without = run(nullptr);
  SurveyBook book;
  const ToyRun with = run(std::make_unique<SurveyedPositionSource>(without.truth, 5, &book));
  ASSERT_EQ(with.frames.size(), 40u);

  // Every 5th frame gave one measurement; each came back decided, and all passed the gate.
  EXPECT_EQ(book.measured, 8);
  EXPECT_EQ(book.decided, 8);
  EXPECT_EQ(book.accepted, 8);
  for (const FusionFrame& f : with.frames) {
    const bool surveyed = f.index % 5 == 4;
    const auto it = std::find_if(f.decisions.begin(), f.decisions.end(),
                                 [](const UnaryDecision& d) { return d.stream == "surveyed"; });
    EXPECT_EQ(it != f.decisions.end(), surveyed) << "frame " << f.index;
    if (surveyed) EXPECT_TRUE(f.keyframe) << "frame " << f.index;
  }
  const nlohmann::json streams = measurementsToJson(with.frames);
  ASSERT_TRUE(streams.contains("surveyed")) << streams.dump();
  EXPECT_EQ(streams["surveyed"]["given"], 8);
  EXPECT_EQ(streams["surveyed"]["accepted"], 8);

  // Without it nothing corrects the start's 3 m; with it the window follows the survey.
  EXPECT_GT(finalError(without), 1.5);
  EXPECT_LT(finalError(with), 0.5);
}

}  // namespace
}  // namespace pidloc
