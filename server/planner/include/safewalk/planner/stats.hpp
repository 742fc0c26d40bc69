// safewalk::planner — small statistics helpers shared by the server's
// statistics, the run summary and the evaluator (one definition of a
// percentile everywhere).
#pragma once

#include <optional>
#include <vector>

namespace safewalk::planner {

/// q-th percentile (q in [0, 100]) with linear interpolation between order
/// statistics (position q/100 * (n - 1), numpy's default); nullopt when empty.
std::optional<double> percentile(std::vector<double> values, double q);

/// percentile(values, 50).
std::optional<double> median(std::vector<double> values);

/// Solve-time statistics (ms).
struct TimeStats {
  std::size_t count = 0;
  double mean = 0.0, p50 = 0.0, p90 = 0.0, p99 = 0.0, max = 0.0;  ///< 0 when count == 0
};
TimeStats time_stats(const std::vector<double>& values_ms);

}  // namespace safewalk::planner
