#pragma once
// How well two orthophotos of one place agree, tile by tile: the sub-pixel shift between them
// (their georeference error, by phase correlation of the grey images) and their mean absolute
// difference in grey levels. For checking a mosaic or a reprojected map against a reference.

#include <Eigen/Core>
#include <vector>

#include "pidloc/io/satellite_map.h"

namespace pidloc {

struct TileAgreement {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();    // map frame
  Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();  // of `other` against `reference`
  double mean_abs_difference = 0.0;                    // grey levels, 0-255
};

// One entry per centre at which both maps hold a `tile` x `tile` px tile with at most
// `max_black_fraction` black (no-data) pixels in `other`; both maps in one map frame, at one
// pixel size (the reference's).
std::vector<TileAgreement> compareMaps(const SatelliteMap& reference, const SatelliteMap& other,
                                       const std::vector<Eigen::Vector2d>& centres, int tile,
                                       double max_black_fraction = 0.0);

}  // namespace pidloc
