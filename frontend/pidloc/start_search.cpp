#include "pidloc/frontend/pidloc/start_search.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>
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
  return distinctCandidates(estimates, agree_m, 0.0, 1).front();
}

std::vector<SearchChoice> distinctCandidates(const std::vector<Pose2>& estimates, double agree_m,
                                             double distinct_m, int count) {
  if (estimates.empty()) throw std::invalid_argument("distinctCandidates: no estimate");
  auto apart = [](const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); };
  std::vector<int> agreeing(estimates.size(), 0);
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    for (const Pose2& other : estimates) agreeing[i] += apart(other, estimates[i]) <= agree_m;
  }
  std::vector<std::size_t> order(estimates.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return agreeing[a] > agreeing[b]; });
  std::vector<SearchChoice> chosen;
  for (const std::size_t i : order) {
    if (int(chosen.size()) == count) break;
    const bool distinct = std::all_of(chosen.begin(), chosen.end(), [&](const SearchChoice& c) {
      return apart(estimates[c.index], estimates[i]) > distinct_m;
    });
    if (distinct) chosen.push_back(SearchChoice{i, agreeing[i]});
  }
  return chosen;
}

std::size_t verifiedCandidate(const std::vector<SearchCandidate>& candidates,
                              double covariance_weight) {
  if (candidates.empty()) throw std::invalid_argument("verifiedCandidate: no candidate");
  const bool with_covariance =
      std::all_of(candidates.begin(), candidates.end(),
                  [](const SearchCandidate& c) { return c.covariance.has_value(); });
  auto score = [&](const SearchCandidate& c) {
    double s = c.choice.agreeing;
    if (with_covariance) {
      // A singular covariance is not infinitely sure.
      const double det = std::max(c.covariance->topLeftCorner<2, 2>().determinant(), 1e-12);
      s -= covariance_weight * std::log(det);
    }
    return s;
  };
  std::size_t best = 0;
  for (std::size_t k = 1; k < candidates.size(); ++k) {
    if (score(candidates[k]) > score(candidates[best])) best = k;  // strictly: ties keep earlier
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
  if (search.candidates < 1)
    fail("candidates must be at least 1, got " + std::to_string(search.candidates));
  if (!(search.covariance_weight >= 0.0))
    fail("covariance_weight must not be negative, got " + std::to_string(search.covariance_weight));
  if (!(search.distinct_m >= 0.0))
    fail("distinct_m must not be negative, got " + std::to_string(search.distinct_m));
}

}  // namespace pidloc
