#pragma once
// MeasurementSource: one kind of absolute information for `pidloc run`'s window: the PIDLoc
// tracker (tracker_source.h), the relocalization search (search_source.h), gravity
// (gravity_source.h), height (height_source.h), or a type of the user's own. The loop
// (cross_view_fusion.h) treats every source alike, in the order they were added:
//
//   measure(frame)       the frame (its scan, the odometry's motion into it) and the window's
//                        prediction in; the measurements the source takes at the frame out:
//                        UnaryMeasurements for the frame's key, each with its own factor and
//                        gate policy (smoother_factors.h), and how much the window is to forget
//                        of its past into the frame;
//   the window           takes the frame's odometry with every source's measurements in one
//                        update (KeyframeSmoother::addFrame), which gates each of them;
//   decided(d, window)   the window's decisions on this source's own measurements, in the order
//                        it gave them, and the window's estimate of the frame after the update;
//   record(out)          what the source did, written into the frame's report (fusion_frame.h).
//
// A new measurement type is one new source with its configuration block, handed to
// CrossViewFusion::addSource(); the loop does not change, and the frame's `decisions` list the
// new measurements beside the others.

#include <optional>
#include <string>
#include <vector>

#include "pidloc/backend/keyframe_smoother.h"
#include "pidloc/io/point_cloud.h"
#include "pidloc/pipeline/fusion_frame.h"

namespace pidloc {

// What a source sees of a frame before the window takes it.
struct SourceFrame {
  std::size_t index = 0;             // the frame; Key(index) is its key in the window
  double time = 0.0;                 // seconds (the scan's timestamp)
  const PointCloud* scan = nullptr;  // none when the scan was unreadable
  Pose3 motion = Pose3::Identity();  // the vehicle's since the previous frame, as the window
                                     // gets it (identity at the first frame)
  double travelled_m = 0.0;          // |motion|'s translation (0 at the first frame)
  bool odometry_tracked = false;     // the odometry registered this frame's scan
  // The window's prediction of the frame: its latest pose moved by `motion` (the start fix at
  // the first frame), and the latest pose's covariance before this frame's odometry noise (the
  // start fix's at the first frame), a little tighter than the window's own prediction.
  Pose3 predicted = Pose3::Identity();
  Matrix6d predicted_covariance = Matrix6d::Zero();
};

// What a source gives the window at a frame.
struct SourceOutput {
  std::vector<UnaryMeasurement> measurements;  // each for Key(frame.index)
  Matrix6d forget = Matrix6d::Zero();  // added to the frame's odometry covariance: the window
                                       // forgets this much of its past into the frame
  GapKind gap = GapKind::kNone;        // what kept the source from a measurement, if anything
  std::string warning;                 // names the frame and what was wrong; empty if nothing
};

// The window's estimate of the frame once it took the frame.
struct WindowAfter {
  Pose3 pose = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Zero();  // lie.h tangent
  bool keyframe = false;
};

class MeasurementSource {
 public:
  virtual ~MeasurementSource() = default;
  virtual SourceOutput measure(const SourceFrame& frame) = 0;
  // `decisions` are the window's on this frame's measurements from this source, in their order.
  virtual void decided(const std::vector<UnaryDecision>& decisions, const WindowAfter& window) {
    (void)decisions;
    (void)window;
  }
  virtual void record(FusionFrame* out) const { (void)out; }
};

}  // namespace pidloc
