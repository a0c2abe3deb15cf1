#pragma once
// The summary every trajectory metric reports, with numpy's definitions (evo's "stats"):
// rmse = sqrt(mean(e^2)), median of an even count = mean of the two middle values.

#include <cstddef>
#include <vector>

namespace pidloc::eval {

struct ErrorStatistics {
  std::size_t count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double max = 0.0;
};

// Throws std::invalid_argument for an empty list: a statistic of nothing is not zero.
ErrorStatistics summarizeErrors(const std::vector<double>& errors);

}  // namespace pidloc::eval
