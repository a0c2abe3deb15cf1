#include "pidloc/eval/error_statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pidloc::eval {

ErrorStatistics summarizeErrors(const std::vector<double>& errors) {
  if (errors.empty()) throw std::invalid_argument("no errors to summarize");
  ErrorStatistics stats;
  stats.count = errors.size();
  stats.max = errors.front();
  double sum = 0.0, sum_of_squares = 0.0;
  for (double e : errors) {
    sum += e;
    sum_of_squares += e * e;
    stats.max = std::max(stats.max, e);
  }
  const double n = static_cast<double>(errors.size());
  stats.mean = sum / n;
  stats.rmse = std::sqrt(sum_of_squares / n);

  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t middle = sorted.size() / 2;
  stats.median =
      sorted.size() % 2 == 1 ? sorted[middle] : 0.5 * (sorted[middle - 1] + sorted[middle]);
  return stats;
}

}  // namespace pidloc::eval
