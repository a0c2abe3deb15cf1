#include "pidloc/frontend/pidloc/refinement.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "pidloc/frontend/pidloc/localization_metrics.h"

namespace pidloc {
namespace {
double fraction(std::size_t part, std::size_t whole) {
  return whole == 0 ? 0.0 : double(part) / double(whole);
}
}  // namespace

Refinement refinement(const std::vector<RefinementSample>& samples,
                      const std::vector<double>& edges) {
  Refinement r;
  r.samples = samples.size();
  std::vector<double> start, final_error, start_yaw, final_yaw;
  std::size_t improved = 0, above_1m = 0, improved_above_1m = 0;
  // Pooled x and y components: sums for the least-squares line final = a + slope * start.
  double n = 0, ss = 0, sf = 0, sss = 0, sff = 0, ssf = 0;
  for (const RefinementSample& s : samples) {
    const double d0 = s.start_error.norm(), d1 = s.final_error.norm();
    start.push_back(d0);
    final_error.push_back(d1);
    start_yaw.push_back(s.start_yaw_deg);
    final_yaw.push_back(s.final_yaw_deg);
    improved += d1 < d0;
    if (d0 > 1.0) {
      ++above_1m;
      improved_above_1m += d1 < d0;
    }
    for (int k = 0; k < 2; ++k) {
      const double a = s.start_error[k], b = s.final_error[k];
      n += 1;
      ss += a;
      sf += b;
      sss += a * a;
      sff += b * b;
      ssf += a * b;
    }
  }
  r.start_median_m = median(start);
  r.final_median_m = median(final_error);
  r.start_yaw_median_deg = median(start_yaw);
  r.final_yaw_median_deg = median(final_yaw);
  r.improved_fraction = fraction(improved, samples.size());
  r.improved_fraction_above_1m = fraction(improved_above_1m, above_1m);
  if (n > 1) {
    const double var_s = sss - ss * ss / n, var_f = sff - sf * sf / n, cov = ssf - ss * sf / n;
    if (var_s > 1e-12) r.slope = cov / var_s;
    if (var_s > 1e-12 && var_f > 1e-12) r.correlation = cov / std::sqrt(var_s * var_f);
  }
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    RefinementBin bin;
    bin.from_m = edges[b];
    bin.to_m = edges[b + 1];
    std::vector<double> s0, s1;
    std::size_t better = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (start[i] < bin.from_m || start[i] >= bin.to_m) continue;
      s0.push_back(start[i]);
      s1.push_back(final_error[i]);
      better += final_error[i] < start[i];
    }
    bin.samples = s0.size();
    bin.start_median_m = median(s0);
    bin.final_median_m = median(s1);
    bin.improved_fraction = fraction(better, s0.size());
    r.bins.push_back(bin);
  }
  return r;
}

std::string refinementJson(const Refinement& r) {
  nlohmann::ordered_json j;
  j["samples"] = r.samples;
  j["start_median_m"] = r.start_median_m;
  j["final_median_m"] = r.final_median_m;
  j["start_yaw_median_deg"] = r.start_yaw_median_deg;
  j["final_yaw_median_deg"] = r.final_yaw_median_deg;
  j["slope"] = r.slope;
  j["correlation"] = r.correlation;
  j["improved_fraction"] = r.improved_fraction;
  j["improved_fraction_above_1m"] = r.improved_fraction_above_1m;
  j["bins"] = nlohmann::ordered_json::array();
  for (const RefinementBin& b : r.bins) {
    j["bins"].push_back({{"from_m", b.from_m},
                         {"to_m", b.to_m},
                         {"samples", b.samples},
                         {"start_median_m", b.start_median_m},
                         {"final_median_m", b.final_median_m},
                         {"improved_fraction", b.improved_fraction}});
  }
  return j.dump(2);
}

}  // namespace pidloc
