#include "pidloc/io/map_agreement.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace pidloc {
namespace {
cv::Mat grey(const SatelliteTile& tile) {
  cv::Mat g;
  cv::cvtColor(tile.image, g, cv::COLOR_BGR2GRAY);
  g.convertTo(g, CV_64F);
  return g;
}

double blackFraction(const cv::Mat& bgr) {
  cv::Mat black;
  cv::inRange(bgr, cv::Scalar::all(0), cv::Scalar::all(0), black);
  return double(cv::countNonZero(black)) / double(black.total());
}
}  // namespace

std::vector<TileAgreement> compareMaps(const SatelliteMap& reference, const SatelliteMap& other,
                                       const std::vector<Eigen::Vector2d>& centres, int tile,
                                       double max_black_fraction) {
  if (std::abs(other.metresPerPixel() / reference.metresPerPixel() - 1.0) > 1e-6) {
    throw std::invalid_argument("compareMaps: the maps' pixel sizes differ");
  }
  std::vector<TileAgreement> out;
  for (const Eigen::Vector2d& centre : centres) {
    if (!reference.covers(centre, tile, tile) || !other.covers(centre, tile, tile)) continue;
    const SatelliteTile a = reference.tileAround(centre, tile, tile);
    const SatelliteTile b = other.tileAround(centre, tile, tile);
    if (blackFraction(b.image) > max_black_fraction) continue;
    const cv::Mat ga = grey(a), gb = grey(b);
    const cv::Point2d shift = cv::phaseCorrelate(ga, gb);
    out.push_back({centre, {shift.x, shift.y}, cv::mean(cv::abs(ga - gb))[0]});
  }
  return out;
}

}  // namespace pidloc
