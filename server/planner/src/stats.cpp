#include "safewalk/planner/stats.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::planner {

std::optional<double> percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(q, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return values[lo] + (values[hi] - values[lo]) * frac;
}

std::optional<double> median(std::vector<double> values) { return percentile(std::move(values), 50.0); }

TimeStats time_stats(const std::vector<double>& v) {
  TimeStats s;
  s.count = v.size();
  if (v.empty()) return s;
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.p50 = *percentile(v, 50.0);
  s.p90 = *percentile(v, 90.0);
  s.p99 = *percentile(v, 99.0);
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

}  // namespace safewalk::planner
