#pragma once
// MapLocalizer: one PIDLoc run from one start against the satellite map. The tile is cut around
// the start (the honest protocol: nothing in the input marks where the answer is), the frame's
// camera image and scan become the network's frame, and the model refines the start. The tracker
// source runs it once per fix, the relocalization search once per probe and pass.
//
// Bad input never stops the run: an unreadable scan, a tile outside the map or over no-data
// pixels (more than localization.max_nodata_fraction black in every band, GDAL's usual no-data
// value for imagery), a missing image or a frame with too few LiDAR points in view give no
// estimate, with a gap and a warning that say why.

#include <cstddef>
#include <string>

#include "pidloc/frontend/pidloc/localizer.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/io/sequence.h"
#include "pidloc/pipeline/fusion_config.h"
#include "pidloc/pipeline/fusion_frame.h"

namespace pidloc {

class MapLocalizer {
 public:
  // `sequence` must be a raw drive (its IMU calibration gives the vehicle frame PIDLoc
  // estimates), else DataError. The references must outlive the localizer.
  MapLocalizer(const Sequence& sequence, const SatelliteMap& map, const LocalizationConfig& config);

  // `model` refines `start` (map frame) at `frame` against the tile cut around it; `scan` is
  // null when unreadable. Without an estimate, `gap` and `warning` say why. The estimate's
  // covariance, when the model has a covariance head, includes the configured floors.
  FixAttempt refine(std::size_t frame, const PointCloud* scan, const Pose2& start,
                    const PidlocLocalizer& model, GapKind* gap, std::string* warning) const;

  const SatelliteMap& map() const { return map_; }
  const Pose3& vehicleFromLidar() const { return vehicle_from_lidar_; }

 private:
  const Sequence& sequence_;
  const SatelliteMap& map_;
  LocalizationConfig config_;
  Pose3 vehicle_from_lidar_;
};

}  // namespace pidloc
