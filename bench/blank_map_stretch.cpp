// Makes a satellite map with a gap: a copy of a drive's GeoTIFF in which every pixel within
// `radius_m` of the drive's true path between `start_m` and `start_m + length_m` of travelled
// distance is black (no data), as a tunnel or a hole in the imagery would be. Used by
// bench/run_report.sh to show that `pidloc run` goes on with odometry alone and recovers.
//
//   blank_map_stretch DRIVE IN.tif OUT.tif START_M LENGTH_M [RADIUS_M=60]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <opencv2/imgproc.hpp>

#include "pidloc/io/geodesy.h"
#include "pidloc/io/satellite_map.h"
#include "pidloc/io/sequence.h"

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: %s DRIVE IN.tif OUT.tif START_M LENGTH_M [RADIUS_M]\n", argv[0]);
    return 2;
  }
  try {
    using namespace pidloc;
    const auto sequence = Sequence::open(argv[1]);
    const SatelliteMap map = SatelliteMap::open(argv[2]);
    const double start = std::atof(argv[4]), length = std::atof(argv[5]);
    const double radius = argc > 6 ? std::atof(argv[6]) : 60.0;
    if (!sequence->oxts() || !map.origin()) {
      std::fprintf(stderr, "blank_map_stretch: need a raw drive and a map with its origin\n");
      return 1;
    }
    const LocalEnuFrame enu(*map.origin());
    cv::Mat image = map.image();
    const double mpp = map.metresPerPixel();
    double travelled = 0.0;
    Eigen::Vector2d previous = enu.poseOf(sequence->oxts()->front()).translation().head<2>();
    std::size_t blanked = 0;
    for (const OxtsPacket& packet : *sequence->oxts()) {
      const Eigen::Vector2d p = enu.poseOf(packet).translation().head<2>();
      travelled += (p - previous).norm();
      previous = p;
      if (travelled < start || travelled > start + length) continue;
      const cv::Point centre(int((p.x() - map.topLeft().x()) / mpp),
                             int((map.topLeft().y() - p.y()) / mpp));
      cv::circle(image, centre, int(radius / mpp), cv::Scalar(0, 0, 0), cv::FILLED);
      ++blanked;
    }
    SatelliteMap::write(argv[3], image, *map.origin(), mpp, map.topLeft());
    std::printf("blank_map_stretch: %zu poses between %.0f and %.0f m blanked (radius %.0f m)\n",
                blanked, start, start + length, radius);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "blank_map_stretch: %s\n", e.what());
    return 1;
  }
}
