#include "pidloc/pipeline/cross_view_fusion.h"

#include <fmt/format.h>

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "pidloc/factors/absolute_pose_factor.h"
#include "pidloc/factors/chi_square.h"
#include "pidloc/factors/innovation_gate.h"
#include "pidloc/frontend/io/data_error.h"
#include "pidloc/geometry/lie.h"

namespace pidloc {
namespace {
constexpr double kDegree = M_PI / 180.0;

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// What a fix told the window, as an offset from the prediction it started at.
FixOffset offsetFromPrediction(const FixAttempt& fix) {
  if (!fix.factor) return {};
  return {planarError(fix.factor->pose, fix.predicted), fix.factor->covariance};
}

// Pixels of a BGR tile that are black in every band: GDAL's usual no-data value for imagery,
// and what a mosaic shows where it has no picture.
double noDataFraction(const cv::Mat& bgr) {
  std::vector<cv::Mat> bands;
  cv::split(bgr, bands);
  cv::Mat brightest;
  cv::max(bands[0], bands[1], brightest);
  cv::max(brightest, bands[2], brightest);
  return 1.0 - double(cv::countNonZero(brightest)) / double(brightest.total());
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
    case GapKind::kNone:
      break;
  }
  return "";
}

Pose3 initialFixPose(const Pose3& true_pose, const InitialFixConfig& c) {
  Pose3 pose = true_pose;
  pose.translation() += Eigen::Vector3d(c.error_x_m, c.error_y_m, 0.0);
  pose.linear() =
      Eigen::AngleAxisd(c.error_yaw_deg * kDegree, Eigen::Vector3d::UnitZ()) * true_pose.linear();
  return pose;
}

Matrix6d initialFixCovariance(const InitialFixConfig& c) {
  Vector6d sigma;
  const double tilt = c.sigma_roll_pitch_deg * kDegree;
  sigma << c.sigma_xy_m, c.sigma_xy_m, c.sigma_z_m, tilt, tilt, c.sigma_yaw_deg * kDegree;
  // The rotation part of lie.h's tangent is body-frame; for a vehicle that is nearly level,
  // body roll/pitch/yaw are the map's, close enough for a prior this loose.
  return sigma.cwiseAbs2().asDiagonal();
}

Vector6d twistOf(const OxtsPacket& p) {
  Vector6d twist;
  twist << p.vf, p.vl, p.vu, p.wf, p.wl, p.wu;
  return twist;
}

Eigen::Vector3d specificForceOf(const OxtsPacket& p) {
  return {p.ax, p.ay, p.az};
}

Matrix6d conjugatedMotionCovariance(const Pose3& V, const Pose3& motion,
                                    const Matrix6d& covariance) {
  const Eigen::Matrix3d R_V = V.linear();
  const Eigen::Vector3d a = R_V.transpose() * V.translation();
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = R_V;
  J.topRightCorner<3, 3>() = R_V * motion.linear() * skew(a);
  J.bottomRightCorner<3, 3>() = R_V;
  return J * covariance * J.transpose();
}

CrossViewFusion::CrossViewFusion(const FusionConfig& config, const Sequence& sequence,
                                 const SatelliteMap& map, const PidlocLocalizer& localizer,
                                 const Pose3& initial_pose,
                                 const std::optional<Vector6d>& initial_twist,
                                 const ElevationMap* elevation, const PidlocLocalizer* wide)
    : config_(config),
      sequence_(sequence),
      map_(map),
      localizer_(localizer),
      initial_pose_(initial_pose),
      odometry_(config.odometry),
      smoother_(config.smoother),
      gravity_(config.gravity),
      odometry_check_(config.odometry_check),
      lock_(config.relocalization) {
  if (!sequence.vehicleFromLidar()) {
    throw DataError(sequence.path().string(), "",
                    "a KITTI raw drive (calib_imu_to_velo.txt gives the vehicle frame PIDLoc "
                    "estimates)",
                    "a " + sequence.layout() + " sequence");
  }
  vehicle_from_lidar_ = *sequence.vehicleFromLidar();
  const PidlocDataConfig& data = localizer.config().data;
  if (std::abs(map.metresPerPixel() / data.tile_metres_per_pixel - 1.0) > 0.01) {
    throw DataError(map.path().string(), "resolution",
                    fmt::format("{:.5f} m per pixel, the model's data.tile_metres_per_pixel",
                                data.tile_metres_per_pixel),
                    fmt::format("{:.5f}", map.metresPerPixel()));
  }
  if (!localizer.hasCovariance()) {
    throw DataError(config.localization.model, "",
                    "a PIDLoc model with a covariance head (network.covariance_head: diagonal)",
                    "a model without one");
  }
  if (sequence.size() == 0) throw DataError(sequence.path().string(), "", "at least one scan");
  wide_ = config.relocalization.enabled ? wide : nullptr;
  if (wide_) {
    const PidlocDataConfig& w = wide_->config().data;
    if (w.tile_size != data.tile_size ||
        std::abs(w.tile_metres_per_pixel / data.tile_metres_per_pixel - 1.0) > 0.01) {
      throw DataError(
          config.relocalization.model, "data",
          fmt::format("the tracker's tiles ({} px at {:.5f} m per pixel)", data.tile_size,
                      data.tile_metres_per_pixel),
          fmt::format("{} px at {:.5f} m per pixel", w.tile_size, w.tile_metres_per_pixel));
    }
  }
  elevation_ = config.elevation.enabled ? elevation : nullptr;
  if (elevation_ && map.origin()) {
    const GeodeticPoint a = elevation_->origin();
    const GeodeticPoint b = *map.origin();
    if (std::abs(a.lat - b.lat) > 1e-9 || std::abs(a.lon - b.lon) > 1e-9 ||
        std::abs(a.alt - b.alt) > 1e-3) {
      throw DataError(
          elevation_->path().string(), "metadata PIDLOC_ORIGIN_LAT/LON/ALT",
          fmt::format("the satellite map's origin ({:.9f}, {:.9f}, {:.3f})", b.lat, b.lon, b.alt),
          fmt::format("({:.9f}, {:.9f}, {:.3f})", a.lat, a.lon, a.alt));
    }
  }
  const bool accelerometers = config.gravity.enabled || config.odometry_check.enabled;
  if (accelerometers && (!sequence.oxts() || sequence.oxts()->size() < sequence.size())) {
    throw DataError(sequence.path().string() + "/oxts", "",
                    "one OXTS packet per scan for the accelerometers (or gravity.enabled and "
                    "odometry_check.enabled: false)",
                    fmt::format("{} packets for {} scans",
                                sequence.oxts() ? sequence.oxts()->size() : 0, sequence.size()));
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

FixAttempt CrossViewFusion::attemptFix(std::size_t frame, const std::optional<PointCloud>& scan,
                                       const Pose2& start, const PidlocLocalizer& model,
                                       GapKind* gap, std::string* warning) const {
  FixAttempt fix;
  fix.predicted = start;
  const PidlocDataConfig& data = model.config().data;
  const Eigen::Vector2d centre = fix.predicted.translation();
  auto skip = [&](GapKind kind, const std::string& why) {
    *gap = kind;
    *warning = fmt::format("frame {}: no PIDLoc fix: {}", frame, why);
    return fix;
  };
  if (!scan) return skip(GapKind::kScan, "the scan is unreadable");
  if (!map_.covers(centre, data.tile_size, data.tile_size)) {
    return skip(GapKind::kMap, fmt::format("the satellite map {} does not cover ({:.1f}, {:.1f}) m",
                                           map_.path().string(), centre.x(), centre.y()));
  }
  SatelliteTile tile;
  try {
    tile = map_.tileAround(centre, data.tile_size, data.tile_size);
  } catch (const DataError& e) {
    return skip(GapKind::kMap, e.what());  // an unreadable block of the GeoTIFF
  }
  const double nodata = noDataFraction(tile.image);
  if (nodata > config_.localization.max_nodata_fraction) {
    return skip(GapKind::kMap, fmt::format("{:.0f} % of the satellite tile at ({:.1f}, {:.1f}) m "
                                           "has no data",
                                           100.0 * nodata, centre.x(), centre.y()));
  }
  if (!sequence_.hasImage(frame)) return skip(GapKind::kImage, "the camera image is missing");
  cv::Mat image;
  try {
    image = sequence_.image(frame);
  } catch (const DataError& e) {
    return skip(GapKind::kImage, e.what());
  }
  PidlocFrame input;
  try {
    const Pose3& velo_to_camera = sequence_.camera().velo_to_camera;
    input = makeFrame(data, image, tile.image, transformPoints(*scan, velo_to_camera),
                      sequence_.camera().K, vehicle_from_lidar_ * velo_to_camera.inverse(),
                      tile.metres_per_pixel,
                      sequence_.path().string() + fmt::format(" frame {}", frame), frame);
  } catch (const DataError& e) {
    return skip(GapKind::kView, e.what());  // too few LiDAR points in the camera's view
  }
  // The tile is centred on the start: PIDLoc starts at (0, 0, start yaw) in its frame.
  input.initial = Pose2{0.0, 0.0, fix.predicted.yaw};
  input.ground_truth = input.initial;
  const PidlocResult result = model.localize(input);
  fix.measured = Pose2{centre.x() + result.pose.x, centre.y() + result.pose.y, result.pose.yaw};
  if (!result.covariance) return fix;  // the wide model has no covariance head
  const double floor_yaw = config_.localization.floor_sigma_yaw_deg * kDegree;
  // The network computes in float: symmetrize before the factor checks it.
  fix.covariance = 0.5 * (*result.covariance + result.covariance->transpose());
  fix.covariance.diagonal() +=
      Eigen::Vector3d(std::pow(config_.localization.floor_sigma_xy_m, 2),
                      std::pow(config_.localization.floor_sigma_xy_m, 2), floor_yaw * floor_yaw);
  return fix;
}

// The loop body, as KISS-ICP's RegisterFrame: odometry, predict, measure what is due, update the
// window, keep the books.
FusionFrame CrossViewFusion::step() {
  if (done()) throw std::logic_error("CrossViewFusion::step: every frame is processed");
  FusionFrame out;
  out.index = next_;
  out.time = sequence_.time(next_);
  const OdometryStep odometry = trackOdometry(&out);
  const Pose3 predicted = next_ == 0 ? initial_pose_ : smoother_.currentPose() * odometry.motion;
  const DueMeasurements due = measure(odometry, predicted, &out);
  updateWindow(odometry, due, &out);
  keepAnchor(odometry.motion, out.keyframe);
  ++next_;
  return out;
}

CrossViewFusion::OdometryStep CrossViewFusion::trackOdometry(FusionFrame* out) {
  const auto started = std::chrono::steady_clock::now();
  std::string scan_error;
  OdometryStep step;
  step.scan = nextScan(&scan_error);
  odometry::OdometryFrame odo;
  if (step.scan) {
    odo = odometry_.registerFrame(*step.scan, out->time);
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
  if (config_.odometry_check.enabled && next_ > 0) {
    checkAgainstAccelerometers(odo.flags, &step, out);
  }
  out->odometry_ms = millisecondsSince(started);
  return step;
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

CrossViewFusion::DueMeasurements CrossViewFusion::measure(const OdometryStep& odometry,
                                                          const Pose3& predicted,
                                                          FusionFrame* out) {
  DueMeasurements due;
  const double travelled = next_ == 0 ? 0.0 : odometry.motion.translation().norm();

  // PIDLoc at the first frame and then every interval_m metres, from the predicted pose: the
  // tracker while it has lock, else a relocalization search with the wide model.
  distance_since_fix_ += travelled;
  if (!lock_.lost()) {
    grid_.reset();  // a loss starts its hypotheses afresh
  } else if (grid_) {
    grid_->addMotion(toPose2(odometry.motion));
  }
  const double interval =
      lock_.lost() ? config_.relocalization.search_interval_m : config_.localization.interval_m;
  if (next_ == 0 || distance_since_fix_ >= interval) {
    distance_since_fix_ = 0.0;
    const auto started = std::chrono::steady_clock::now();
    // Whether the prediction is beyond the tracker's range, and how far from it a search may land.
    const Matrix6d predicted_covariance =
        next_ == 0 ? initialFixCovariance(config_.initial_fix) : smoother_.currentCovariance();
    if (wide_ && !lock_.lost()) {
      if (auto why = lock_.beforeFix(predicted_covariance)) {
        out->lock_events.push_back({LockEvent::Kind::kLost, std::move(*why)});
      }
    }
    GapKind gap = GapKind::kNone;
    std::string warning;
    if (lock_.lost()) {
      out->search = search(next_, odometry.scan, predicted, &gap, &warning);
      if (out->search->found) {
        out->search->lookalike_log_odds =
            lookalikeLogOdds(config_.relocalization, out->search->start,
                             lock_.doubtForSearches(predicted_covariance.topLeftCorner<2, 2>()),
                             out->search->found->pose);
        weighInGrid(predicted, predicted_covariance, &*out->search, &due);
      }
      // Overruled, the window takes the grid's estimate (weighInGrid) instead of the search.
      if (out->search->found && !out->search->lookalike() && !out->search->overruled) {
        // The search enters the window as a wide fix: the searches, the start prior and the
        // odometry together are the estimate the next search starts from.
        due.absolute =
            AbsoluteMeasurement{out->search->found->pose, out->search->found->covariance};
      }
    } else {
      out->fix = attemptFix(next_, odometry.scan, toPose2(predicted), localizer_, &gap, &warning);
      if (out->fix->measured) {
        out->fix->factor = config_.localization.fix_errors.factorFor(
            *out->fix->measured, out->fix->covariance, out->fix->predicted);
        due.absolute = out->fix->factor;
        if (wide_) reanchorOnAgreeingFixes(predicted, predicted_covariance, out, &due);
      }
    }
    if (out->gap == GapKind::kNone) {
      out->gap = gap;
      // The odometry check's warning, if any, stays beside the fix's.
      out->warning = out->warning.empty() || warning.empty() ? out->warning + warning
                                                             : out->warning + "; " + warning;
    }
    out->pidloc_ms = millisecondsSince(started);
  }

  // Gravity when an accelerometer window closes, from frames the odometry tracked.
  if (config_.gravity.enabled) {
    const OxtsPacket& imu = (*sequence_.oxts())[next_];
    const bool tracked =
        !(odometry.flags & (odometry::kOdometryFailed | odometry::kOdometryInitial));
    out->gravity = gravity_.addFrame(out->time, specificForceOf(imu), odometry.motion, tracked);
    if (out->gravity && out->gravity->accepted) {
      due.gravity = GravityMeasurement{out->gravity->up, config_.gravity.sigma_deg * kDegree};
    }
  }

  // The terrain model's plane at the predicted position every elevation.interval_m metres.
  if (elevation_ && next_ > 0) {
    distance_since_height_ += travelled;
    if (distance_since_height_ >= config_.elevation.interval_m) {
      distance_since_height_ = 0.0;
      out->height_attempted = true;
      TerrainPlane plane;
      plane.centre = predicted.translation().head<2>();
      if (const auto z = elevation_->heightAt(plane.centre, &plane.gradient)) {
        plane.height = *z;
        out->terrain = plane;
        due.height =
            HeightMeasurement{plane, config_.elevation.body_height_m, config_.elevation.sigma_m};
      }
    }
  }
  return due;
}

void CrossViewFusion::updateWindow(const OdometryStep& odometry, const DueMeasurements& due,
                                   FusionFrame* out) {
  const auto started = std::chrono::steady_clock::now();
  const Key key = Key(next_);
  SmootherUpdate update;
  if (next_ == 0) {
    smoother_.initialize(key, initial_pose_, initialFixCovariance(config_.initial_fix));
    if (due.absolute) update = smoother_.addAbsolute(key, *due.absolute);
    update.keyframe = true;
  } else {
    update = smoother_.addFrame(key, odometry.motion, odometry.covariance + due.forget,
                                due.absolute, due.gravity, due.height);
  }
  out->backend_ms = millisecondsSince(started);
  if (out->fix) {
    out->fix->decision = update.absolute;
    out->fix->mahalanobis_squared = update.absolute_mahalanobis_squared;
    const bool gated = update.absolute == GateDecision::kAccepted ||
                       update.absolute == GateDecision::kRejectedByGate;
    if (wide_ && gated) {
      if (auto why = lock_.afterFix(update.absolute == GateDecision::kAccepted,
                                    offsetFromPrediction(*out->fix))) {
        out->lock_events.push_back({LockEvent::Kind::kLost, std::move(*why)});
      }
    }
  }
  out->online_pose = smoother_.currentPose();
  out->online_covariance = smoother_.currentCovariance();
  if (out->search) {
    out->search->decision = update.absolute;
    const bool confirmed = !out->search->overruled && update.absolute == GateDecision::kAccepted &&
                           lock_.confirms(out->search->found->pose, out->search->start);
    if (auto how = lock_.afterSearch(confirmed, out->online_covariance)) {
      out->lock_events.push_back({LockEvent::Kind::kRecovered, std::move(*how)});
    }
  }
  out->lost = lock_.lost();
  out->gravity_decision = update.gravity;
  out->height_decision = update.height;
  out->keyframe = update.keyframe;
}

void CrossViewFusion::reanchorOnAgreeingFixes(const Pose3& predicted,
                                              const Matrix6d& predicted_covariance,
                                              FusionFrame* out, DueMeasurements* due) {
  // Without a gate no fix fails it, and none can disprove the window.
  const double gate_confidence = config_.smoother.gate_confidence;
  if (gate_confidence <= 0.0) return;
  // The gate's test (innovation_gate.h) ahead of the window, against the last pose's covariance
  // without this step's odometry noise: a little stricter than the window's own.
  const AbsoluteMeasurement& m = *out->fix->factor;
  const FixOffset fix = offsetFromPrediction(*out->fix);
  const bool fails_gate =
      !innovationOf(AbsolutePoseFactor(m.pose, m.covariance), predicted, predicted_covariance)
           .accepts(gate_confidence);
  std::optional<std::string> why = lock_.reanchors(fix, fails_gate, gate_confidence);
  if (!why) return;
  // Forgetting by the offset (at least the tracker's trained range) lets the fix pass the gate
  // and place the window; the keyframes before this one stay where they were.
  const RelocalizationConfig& c = config_.relocalization;
  const double xy =
      std::max(fix.offset.head<2>().squaredNorm(), std::pow(2.0 * c.capture_sigma_xy_m, 2));
  const double yaw =
      std::max(fix.offset(2) * fix.offset(2), std::pow(2.0 * c.capture_sigma_yaw_deg * kDegree, 2));
  due->forget.diagonal() << xy, xy, 0.0, 0.0, 0.0, yaw;
  out->lock_events.push_back({LockEvent::Kind::kReanchored, std::move(*why)});
}

void CrossViewFusion::weighInGrid(const Pose3& predicted, const Matrix6d& predicted_covariance,
                                  SearchAttempt* attempt, DueMeasurements* due) {
  const RelocalizationConfig& c = config_.relocalization;
  if (!c.grid.enabled) return;
  const Pose2 prediction = toPose2(predicted);
  Eigen::Matrix3d doubt = planarCovariance(predicted_covariance);
  doubt.topLeftCorner<2, 2>() = lock_.doubtForSearches(doubt.topLeftCorner<2, 2>());
  if (!grid_) grid_.emplace(c.grid, searchErrorModel(c), prediction, doubt);
  grid_->addSearch(attempt->found->pose, attempt->start.yaw);
  const HypothesisGrid::Estimate estimate = grid_->estimate();
  attempt->grid = estimate;
  const Eigen::Vector3d e = planarError(prediction, estimate.pose);
  attempt->grid_mahalanobis_squared = e.dot((doubt + estimate.covariance).ldlt().solve(e));
  attempt->overruled =
      grid_->searches() >= c.grid.min_searches && estimate.mass >= c.grid.confidence &&
      !estimate.at_edge &&
      attempt->grid_mahalanobis_squared > chiSquareQuantile(3, c.grid.overrule_gate_confidence);
  if (!attempt->overruled) return;
  // The window forgets what it took since the loss: its motion into this frame is as unsure as
  // the window was at the loss, so the grid's estimate, not the past, places it.
  const Eigen::Matrix3d& prior = grid_->prior();
  const double xy = std::max(prior(0, 0), prior(1, 1));
  due->forget.diagonal() << xy, xy, 0.0, 0.0, 0.0, prior(2, 2);
  due->absolute = AbsoluteMeasurement{estimate.pose, estimate.covariance};
}

SearchAttempt CrossViewFusion::search(std::size_t frame, const std::optional<PointCloud>& scan,
                                      const Pose3& predicted, GapKind* gap,
                                      std::string* warning) const {
  const RelocalizationConfig& c = config_.relocalization;
  SearchAttempt attempt;
  attempt.start = toPose2(predicted);
  std::vector<Pose2> outputs;  // of the probes that completed
  for (const Pose2& start : probeStarts(c, attempt.start)) {
    SearchProbe probe{start, {}};
    Pose2 current = start;
    for (int pass = 0; pass < c.passes; ++pass) {
      GapKind probe_gap = GapKind::kNone;
      std::string probe_warning;
      const FixAttempt fix = attemptFix(frame, scan, current, *wide_, &probe_gap, &probe_warning);
      if (!fix.measured) {  // a gap (its tile off the map, say): this probe ends here
        if (*gap == GapKind::kNone) {
          *gap = probe_gap;
          *warning = probe_warning;
        }
        break;
      }
      current = *fix.measured;
      probe.passes.push_back(current);
    }
    if (int(probe.passes.size()) == c.passes) outputs.push_back(current);
    attempt.probes.push_back(std::move(probe));
  }
  if (!outputs.empty()) {
    attempt.found = combineProbes(c, attempt.start, outputs);
    // A frame's gap is what kept it from a measurement; the search gave one.
    *gap = GapKind::kNone;
    warning->clear();
  }
  return attempt;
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
