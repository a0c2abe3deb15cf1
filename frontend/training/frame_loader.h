#pragma once
// PIDLoc frames from the cross-view KITTI layout (io/cross_view.h), for training and
// single-frame evaluation: the frame (frontend/pidloc/frame.h) with its ground truth and a
// starting pose. Where the tile is centred is the protocol (data.tiles):
//  - around-start (default): the tile is cut from the drive's GeoTIFF (satellite/<drive>.tif)
//    around the perturbed starting pose, as `pidloc run` cuts it around its prediction. The
//    initial pose is (0, 0, yaw_start) and the ground truth lies wherever the perturbation put
//    it; nothing in the input marks where the answer is.
//  - ground-truth: the layout's satmap/ tile, centred on the frame's IMU position, so the ground
//    truth is (0, 0, yaw_oxts) and the initial pose is the perturbation. A network trained this
//    way learns that the answer is at the centre (PIDLoc, Sec. 4); comparison only.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pidloc/frontend/pidloc/frame.h"
#include "pidloc/frontend/pidloc/pidloc_config.h"
#include "pidloc/geometry/pose.h"
#include "pidloc/io/cross_view.h"
#include "pidloc/io/satellite_tile.h"

namespace pidloc {

// Photometric augmentation for training (train.colour_jitter = strength in [0, 1]), in place on a
// frame's normalised images. Simulated areas differ in their palettes (sim/world_style.h), and a
// network trained on a few palettes learns the colours rather than the layout. Two draws:
//  - a palette change shared by both images, so the ground-satellite correspondence stays true:
//    with probability 0.5 * strength the colour channels are permuted, and every channel is
//    scaled by its own gain in 1 +- 0.3 * strength;
//  - an appearance change drawn for each image alone, as between a camera and an orthophoto:
//    brightness +- 0.15 * strength, contrast and saturation 1 +- 0.3 * strength.
// Both apply to RGB in [0, 1] (before the ImageNet normalisation) and clamp to that range. The
// draw is fixed by `seed`, so a training run stays deterministic. Strength 0 leaves the frame.
void jitterColours(PidlocFrame& frame, double strength, std::uint64_t seed);

// A frame before its starting pose is drawn: images, points and the truth, and under the
// around-start protocol the piece of the drive's map from which every tile within `margin_m` of
// the truth can be cut. The trainer keeps these and draws a new start for every sample.
struct FrameSource {
  PidlocFrame frame;      // satellite filled only under ground-truth tiles
  Pose2 truth_in_map;     // around-start: the IMU pose in the map frame
  OrthophotoPatch patch;  // around-start: the map around the truth
  std::string map_path;   // names the map in errors
};

class CrossViewFrames {
 public:
  // Reads `<root>/<split>_files.txt`. Calibration is read once per date.
  CrossViewFrames(std::filesystem::path root, const std::string& split, PidlocDataConfig config);
  ~CrossViewFrames();

  std::size_t size() const { return entries_.size(); }
  const SplitEntry& entry(std::size_t i) const { return entries_.at(i); }
  // The frame with the split line's perturbation (zero for training lines), or with
  // `initial_offset` (x, y metres, yaw radians) added to the ground truth.
  PidlocFrame load(std::size_t i) const;
  PidlocFrame load(std::size_t i, const Pose2& initial_offset) const;
  // Frame i without a start: its patch holds every tile centred within margin_m (each axis) of
  // the truth moved by `centre_offset` (East-North metres). place() then makes the frame for one
  // perturbation; load(i, offset) is place(source(i, 0, offset), offset).
  FrameSource source(std::size_t i, double margin_m,
                     const Eigen::Vector2d& centre_offset = Eigen::Vector2d::Zero()) const;
  // Whether the tile around a start `offset` from the truth lies inside the drive's map (always
  // under ground-truth tiles): a start off the map has no tile to cut, and load() would fail.
  bool mapCovers(std::size_t i, const Pose2& offset) const;
  PidlocFrame place(const FrameSource& source, const Pose2& initial_offset) const;

 private:
  struct Calibration;
  struct DriveMap;
  const Calibration& calibration(const std::string& date) const;
  const DriveMap& driveMap(const std::string& date, const std::string& drive) const;

  std::filesystem::path root_;
  CrossViewLayout layout_;
  std::vector<SplitEntry> entries_;
  PidlocDataConfig config_;
  mutable std::map<std::string, std::shared_ptr<Calibration>> calibrations_;
  mutable std::map<std::string, std::shared_ptr<DriveMap>> maps_;
};

// The split line's perturbation in metres and radians: (shift_x * sx, shift_y * sy, theta * syaw).
Pose2 splitOffset(const SplitEntry& entry, const PidlocDataConfig& config);

}  // namespace pidloc
