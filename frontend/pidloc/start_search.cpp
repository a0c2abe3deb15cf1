#include "pidloc/frontend/pidloc/start_search.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pidloc {

std::vector<Pose2> searchStarts(const StartSearch& search, const Pose2& start) {
  validate(search);
  std::vector<Pose2> starts{start};
  for (const double radius : search.radii_m) {
    for (int k = 0; k < search.ring_starts; ++k) {
      const double bearing = start.yaw + 2.0 * M_PI * k / search.ring_starts;
      starts.push_back(Pose2{start.x + radius * std::cos(bearing),
                             start.y + radius * std::sin(bearing), start.yaw});
    }
  }
  return starts;
}

SearchChoice mostAgreedEstimate(const std::vector<Pose2>& estimates, double agree_m) {
  if (estimates.empty()) throw std::invalid_argument("mostAgreedEstimate: no estimate");
  SearchChoice best;
  best.agreeing = 0;
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    int agreeing = 0;
    for (const Pose2& other : estimates) {
      if (std::hypot(other.x - estimates[i].x, other.y - estimates[i].y) <= agree_m) ++agreeing;
    }
    if (agreeing > best.agreeing) best = SearchChoice{i, agreeing};  // strictly: ties keep earlier
  }
  return best;
}

void validate(const StartSearch& search) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("start search: " + what); };
  if (search.ring_starts < 1)
    fail("ring_starts must be at least 1, got " + std::to_string(search.ring_starts));
  for (const double radius : search.radii_m) {
    if (!(radius > 0.0)) fail("every radius must be positive, got " + std::to_string(radius));
  }
  if (!(search.agree_m > 0.0))
    fail("agree_m must be positive, got " + std::to_string(search.agree_m));
}

}  // namespace pidloc
