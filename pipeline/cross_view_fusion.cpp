#include "pidloc/pipeline/cross_view_fusion.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pidloc/geometry/lie.h"
#include "pidloc/io/data_error.h"
#include "pidloc/pipeline/gravity_source.h"
#include "pidloc/pipeline/height_source.h"
#include "pidloc/pipeline/search_source.h"
#include "pidloc/pipeline/stopwatch.h"
#include "pidloc/pipeline/tracker_source.h"

namespace pidloc {

namespace {
constexpr double kDegree = M_PI / 180.0;

// The median interval between scans (`fallback` for a single scan): the period a gap is
// measured in.
double medianPeriod(const std::vector<double>& times, double fallback) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < times.size(); ++i) steps.push_back(times[i] - times[i - 1]);
  if (steps.empty()) return fallback;
  std::nth_element(steps.begin(), steps.begin() + long(steps.size() / 2), steps.end());
  return steps[steps.size() / 2];
}
}  // namespace

const char* gapName(GapKind kind) {
  switch (kind) {
    case GapKind::kScan:
      return "scan";
    case GapKind::kImage:
      return "image";
    case GapKind::kMap:
      return "map";
    case GapKind::kView:
      return "view";
    case GapKind::kTime:
      return "time";
    case GapKind::kNone:
      break;
  }
  return "";
}

CrossViewFusion::CrossViewFusion(const FusionConfig& config, const Sequence& sequence,
                                 const SatelliteMap& map, const PidlocLocalizer& localizer,
                                 const Pose3& initial_pose,
                                 const std::optional<Vector6d>& initial_twist,
                                 const ElevationMap* elevation, const PidlocLocalizer* wide)
    : config_(config),
      sequence_(sequence),
      map_(sequence, map, config.localization),
      vehicle_from_lidar_(map_.vehicleFromLidar()),
      initial_pose_(initial_pose),
      odometry_(config.odometry),
      odometry_check_(config.odometry_check),
      smoother_(config.smoother),
      lock_(config.localization.interval_m, config.relocalization) {
  if (sequence.size() == 0) throw DataError(sequence.path().string(), "", "at least one scan");
  median_period_ = medianPeriod(sequence.times(), config.odometry.scan_period);
  // The sources, in the order their measurements enter the window.
  const bool relocalization = config.relocalization.enabled && wide;
  sources_.push_back(
      std::make_unique<TrackerSource>(config, map_, localizer, smoother_, lock_, relocalization));
  if (relocalization) {
    sources_.push_back(std::make_unique<SearchSource>(config.relocalization, map_, *wide, localizer,
                                                      smoother_, lock_));
  }
  if (config.gravity.enabled) {
    sources_.push_back(std::make_unique<GravitySource>(config.gravity, sequence, smoother_));
  }
  if (config.elevation.enabled && elevation) {
    sources_.push_back(
        std::make_unique<HeightSource>(config.elevation, *elevation, map, smoother_));
  }
  if (config.odometry_check.enabled) {
    requireOxtsPerScan(sequence, "or odometry_check.enabled: false");
  }
  if (initial_twist) {
    // The vehicle's motion over one scan interval, carried to the LiDAR: M_l = V^-1 M_v V.
    const double dt = sequence.size() > 1 && sequence.time(1) > sequence.time(0)
                          ? sequence.time(1) - sequence.time(0)
                          : config.odometry.scan_period;
    Pose3 vehicle_motion = Pose3::Identity();
    vehicle_motion.linear() = expSO3(initial_twist->tail<3>() * dt);
    vehicle_motion.translation() = initial_twist->head<3>() * dt;
    odometry_.setInitialMotion(vehicle_from_lidar_.inverse() * vehicle_motion * vehicle_from_lidar_,
                               dt);
    odometry_check_.setInitialVelocity(initial_twist->head<3>());
  }
  prefetch_ = std::async(std::launch::async, [this] { return sequence_.scan(0); });
}

CrossViewFusion::~CrossViewFusion() {
  if (prefetch_.valid()) prefetch_.wait();
}

void CrossViewFusion::addSource(std::unique_ptr<MeasurementSource> source) {
  if (!source) throw std::invalid_argument("CrossViewFusion::addSource: null source");
  sources_.push_back(std::move(source));
}

FusionFrame CrossViewFusion::step() {
  if (done()) throw std::logic_error("CrossViewFusion::step: every frame is processed");
  FusionFrame out;
  out.index = next_;
  out.time = sequence_.time(next_);
  const OdometryStep odometry = trackOdometry(&out);
  const SourceFrame frame = predict(odometry, out.time);
  std::vector<SourceOutput> measured = measure(frame, &out);
  std::vector<std::size_t> counts;
  for (const SourceOutput& m : measured) counts.push_back(m.measurements.size());
  update(odometry, std::move(measured), &out);
  feedBack(counts, &out);
  keepAnchor(odometry.motion, out.keyframe);
  ++next_;
  return out;
}

std::optional<PointCloud> CrossViewFusion::nextScan(std::string* error) {
  std::optional<PointCloud> scan;
  try {
    scan = prefetch_.get();
  } catch (const std::exception& e) {
    *error = e.what();
  }
  // Reading a 2 MB scan takes about as long as registering one: read the next meanwhile.
  const std::size_t following = next_ + 1;
  if (following < sequence_.size()) {
    prefetch_ =
        std::async(std::launch::async, [this, following] { return sequence_.scan(following); });
  }
  return scan;
}

CrossViewFusion::OdometryStep CrossViewFusion::trackOdometry(FusionFrame* out) {
  const Stopwatch stopwatch;
  std::string scan_error;
  OdometryStep step;
  step.scan = nextScan(&scan_error);
  const double interval = next_ == 0 ? 0.0 : out->time - sequence_.time(next_ - 1);
  const bool time_gap = interval > config_.time_gap.max_periods * median_period_;
  if (time_gap) odometry_.restart();
  odometry::OdometryFrame odo;
  if (step.scan) {
    odo = odometry_.registerFrame(*step.scan, out->time);
    // A scan that reads but holds (almost) nothing is as lost as an unreadable one: say so.
    if (step.scan->size() < config_.odometry.min_points) {
      out->gap = GapKind::kScan;
      out->warning = fmt::format(
          "frame {}: scan {} holds {} points (fewer than odometry.min_points = {}), odometry "
          "predicts it",
          next_, sequence_.scanPath(next_).string(), step.scan->size(),
          config_.odometry.min_points);
    }
  } else {
    // No points: the odometry fails the frame and keeps the constant-velocity prediction.
    odo = odometry_.registerFrame(std::vector<Eigen::Vector3d>{}, {}, out->time);
    out->gap = GapKind::kScan;
    out->warning =
        fmt::format("frame {}: scan unreadable, odometry predicts it: {}", next_, scan_error);
  }
  out->odometry_flags = step.flags = odo.flags;
  const Pose3& V = vehicle_from_lidar_;
  step.motion = V * odo.motion * V.inverse();
  step.covariance = conjugatedMotionCovariance(V, odo.motion, odo.covariance);
  if (config_.odometry_fault.applies(next_)) {
    step.motion.translation().x() += config_.odometry_fault.along_m;  // forward, vehicle frame
  }
  // Chained from the vehicle's motions rather than read from the odometry's pose, so that an
  // injected fault stays in the odometry-only trajectory as it does in the fused one.
  odometry_pose_ =
      next_ == 0 ? initial_pose_ * V * odo.pose * V.inverse() : odometry_pose_ * step.motion;
  out->odometry_pose = odometry_pose_;
  out->odometry_covariance = step.covariance;  // the odometry's own, as its pose
  if (time_gap) {
    forgetOverTimeGap(interval, &step, out);
  } else if (config_.odometry_check.enabled && next_ > 0) {
    checkAgainstAccelerometers(odo.flags, &step, out);
  }
  out->odometry_ms = stopwatch.milliseconds();
  return step;
}

void CrossViewFusion::forgetOverTimeGap(double interval, OdometryStep* step, FusionFrame* out) {
  // The car may have gone anywhere a car goes in that time: the window forgets that much.
  const double xy = config_.time_gap.max_speed_m_s * interval;
  const double yaw = std::min(M_PI, config_.time_gap.max_yaw_rate_deg_s * kDegree * interval);
  step->covariance.diagonal() +=
      (Vector6d() << xy * xy, xy * xy, 0.0, 0.0, 0.0, yaw * yaw).finished();
  out->gap = GapKind::kTime;
  out->warning = fmt::format(
      "frame {}: {:.1f} s since the previous scan ({:.0f} median periods of {:.3f} s): the "
      "odometry restarts and the window forgets (1 sigma {:.0f} m, {:.0f} deg)",
      next_, interval, interval / median_period_, median_period_, xy, yaw / kDegree);
}

void CrossViewFusion::checkAgainstAccelerometers(unsigned flags, OdometryStep* step,
                                                 FusionFrame* out) {
  // The window's orientation gives the up axis the accelerometers' gravity is taken out along.
  const Eigen::Vector3d up =
      smoother_.currentPose().linear().transpose() * Eigen::Vector3d::UnitZ();
  const bool measured = !(flags & (odometry::kOdometryFailed | odometry::kOdometryInitial));
  out->odometry_check = odometry_check_.check(
      step->motion, step->covariance, sequence_.time(next_) - sequence_.time(next_ - 1),
      specificForceOf((*sequence_.oxts())[next_ - 1]), specificForceOf((*sequence_.oxts())[next_]),
      up, measured);
  step->motion = out->odometry_check.motion;
  step->covariance = out->odometry_check.covariance;
  if (!out->odometry_check.consistent && out->warning.empty()) {
    out->warning = fmt::format(
        "frame {}: the odometry's speed {:.2f} m/s disagrees with the accelerometers' {:.2f} m/s "
        "(NIS {:.0f}); the accelerometers' motion is used",
        next_, out->odometry_check.odometry_velocity.norm(),
        out->odometry_check.predicted_velocity.norm(), out->odometry_check.nis);
  }
}

SourceFrame CrossViewFusion::predict(const OdometryStep& odometry, double time) const {
  SourceFrame frame;
  frame.index = next_;
  frame.time = time;
  frame.scan = odometry.scan ? &*odometry.scan : nullptr;
  frame.motion = odometry.motion;
  frame.travelled_m = next_ == 0 ? 0.0 : odometry.motion.translation().norm();
  frame.odometry_tracked =
      !(odometry.flags & (odometry::kOdometryFailed | odometry::kOdometryInitial));
  if (next_ == 0) {
    frame.predicted = initial_pose_;
    frame.predicted_covariance = initialFixCovariance(config_.initial_fix);
  } else {
    frame.predicted = smoother_.currentPose() * odometry.motion;
    frame.predicted_covariance = smoother_.currentCovariance();
  }
  return frame;
}

std::vector<SourceOutput> CrossViewFusion::measure(const SourceFrame& frame, FusionFrame* out) {
  std::vector<SourceOutput> measured;
  for (const std::unique_ptr<MeasurementSource>& source : sources_) {
    measured.push_back(source->measure(frame));
    const SourceOutput& m = measured.back();
    // A frame's first gap is what it reports (a lost scan before a missing fix); the odometry
    // check's warning, if any, stays beside a source's.
    if (out->gap != GapKind::kNone) continue;
    out->gap = m.gap;
    out->warning = out->warning.empty() || m.warning.empty() ? out->warning + m.warning
                                                             : out->warning + "; " + m.warning;
  }
  return measured;
}

void CrossViewFusion::update(const OdometryStep& odometry, std::vector<SourceOutput> measured,
                             FusionFrame* out) {
  const Stopwatch stopwatch;
  const Key key = Key(next_);
  std::vector<UnaryMeasurement> measurements;
  Matrix6d forget = Matrix6d::Zero();
  for (SourceOutput& m : measured) {
    forget += m.forget;
    for (UnaryMeasurement& u : m.measurements) measurements.push_back(std::move(u));
  }
  SmootherUpdate update;
  if (next_ == 0) {
    smoother_.initialize(key, initial_pose_, initialFixCovariance(config_.initial_fix));
    if (!measurements.empty()) update = smoother_.addMeasurements(key, std::move(measurements));
    update.keyframe = true;
  } else {
    update = smoother_.addFrame(key, odometry.motion, odometry.covariance + forget,
                                std::move(measurements));
  }
  out->backend_ms = stopwatch.milliseconds();
  out->decisions = std::move(update.measurements);
  out->keyframe = update.keyframe;
  out->online_pose = smoother_.currentPose();
  out->online_covariance = smoother_.currentCovariance();
}

void CrossViewFusion::feedBack(const std::vector<std::size_t>& counts, FusionFrame* out) {
  const WindowAfter window{out->online_pose, out->online_covariance, out->keyframe};
  auto first = out->decisions.begin();
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    const auto last = first + long(counts[i]);
    sources_[i]->decided(std::vector<UnaryDecision>(first, last), window);
    first = last;
  }
  for (const std::unique_ptr<MeasurementSource>& source : sources_) source->record(out);
}

void CrossViewFusion::keepAnchor(const Pose3& motion, bool keyframe) {
  if (keyframe) {
    last_keyframe_ = Key(next_);
    since_keyframe_ = Pose3::Identity();
  } else {
    since_keyframe_ = since_keyframe_ * motion;
  }
  anchors_.emplace_back(last_keyframe_, since_keyframe_);
}

std::vector<Pose3> CrossViewFusion::smoothedTrajectory() const {
  const std::map<Key, Pose3> keyframes = smoother_.window().trajectory();
  std::vector<Pose3> poses;
  poses.reserve(anchors_.size());
  for (const auto& [key, since] : anchors_) poses.push_back(keyframes.at(key) * since);
  return poses;
}

}  // namespace pidloc
