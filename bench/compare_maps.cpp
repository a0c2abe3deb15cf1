// How well a map agrees with a reference map of the same drive (io/map_agreement.h): the
// sub-pixel shift between their tiles (the georeference error) and their mean absolute grey
// difference, at every 10th frame of the drive. For `pidloc mosaic` against the simulator's
// GeoTIFF, and a reprojected map against its original.
//
//   compare_maps REFERENCE.tif OTHER.tif DRIVE [TILE_PX=128]
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "pidloc/io/geodesy.h"
#include "pidloc/io/map_agreement.h"
#include "pidloc/io/sequence.h"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s REFERENCE.tif OTHER.tif DRIVE [TILE_PX]\n", argv[0]);
    return 2;
  }
  try {
    using namespace pidloc;
    const SatelliteMap reference = SatelliteMap::open(argv[1]);
    const auto sequence = Sequence::open(argv[3]);
    if (!reference.origin() || !sequence->oxts()) {
      std::fprintf(stderr, "compare_maps: need a reference with its origin and a raw drive\n");
      return 1;
    }
    // The other map in the reference's frame, warped there if it is not already.
    const SatelliteMap other = SatelliteMap::open(
        argv[2], MapFrameRequest{*reference.origin(), reference.metresPerPixel()});
    if (std::abs(other.origin()->lat - reference.origin()->lat) > 1e-9 ||
        std::abs(other.origin()->lon - reference.origin()->lon) > 1e-9) {
      std::fprintf(stderr, "compare_maps: the maps' frames have different origins\n");
      return 1;
    }
    const int tile = argc > 4 ? std::atoi(argv[4]) : 128;
    const LocalEnuFrame enu(*reference.origin());
    std::vector<Eigen::Vector2d> centres;
    const auto& packets = *sequence->oxts();
    for (std::size_t i = 0; i < packets.size(); i += 10) {
      centres.push_back(enu.poseOf(packets[i]).translation().head<2>());
    }
    const std::vector<TileAgreement> tiles = compareMaps(reference, other, centres, tile);
    if (tiles.empty()) {
      std::fprintf(stderr, "compare_maps: no tile lies inside both maps\n");
      return 1;
    }
    std::vector<double> shifts, differences;
    for (const TileAgreement& t : tiles) {
      shifts.push_back(t.shift_px.norm());
      differences.push_back(t.mean_abs_difference);
    }
    std::sort(shifts.begin(), shifts.end());
    double mean_difference = 0.0;
    for (double d : differences) mean_difference += d / differences.size();
    std::printf(
        "%s",
        fmt::format("{} tiles of {} px along the drive: georeference error median {:.3f} "
                    "px, max {:.3f} px; mean absolute difference {:.2f} grey levels\n",
                    tiles.size(), tile, shifts[shifts.size() / 2], shifts.back(), mean_difference)
            .c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "compare_maps: %s\n", e.what());
    return 1;
  }
}
