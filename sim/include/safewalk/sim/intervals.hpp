// safewalk::sim — confidence intervals and paired tests of the evaluator's
// figures: Wilson score intervals of rates, percentile-bootstrap intervals of
// medians (seeded: the same values give the same interval), McNemar's exact
// test and a paired bootstrap of the difference of two strategies' rates on
// the same crowds. docs/results.md (metrics) gives the formulas.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace safewalk::sim {

/// z of a two-sided 95% normal interval (the 0.975 quantile of N(0, 1)).
inline constexpr double kZ95 = 1.959963984540054;
/// Resamples of every bootstrap interval.
inline constexpr int kBootstrapResamples = 2000;

/// [low, high] around an estimate.
struct Interval {
  double estimate = 0.0;
  double low = 0.0;
  double high = 0.0;
};

/// Wilson score interval of the rate k / n:
///   centre = (k + z^2/2) / (n + z^2),
///   half   = z / (n + z^2) sqrt(k (n - k) / n + z^2 / 4);
/// estimate = k / n. nullopt when n == 0; throws std::invalid_argument when k > n.
std::optional<Interval> wilson_interval(std::size_t k, std::size_t n, double z = kZ95);

/// Percentile bootstrap of the median (planner::median): `resamples` samples of
/// values.size() draws with replacement (PortableRng(seed)), the interval is
/// the 2.5th and 97.5th percentiles of their medians; estimate = the median
/// of `values`. nullopt when values is empty.
std::optional<Interval> bootstrap_median_interval(const std::vector<double>& values, std::uint64_t seed,
                                                  int resamples = kBootstrapResamples);

/// Two strategies' outcomes on the same crowds: a[i], b[i] = crowd i failed.
struct PairedComparison {
  std::size_t pairs = 0;
  std::size_t a_only = 0;  ///< crowds where a failed and b did not
  std::size_t b_only = 0;  ///< crowds where b failed and a did not
  std::size_t both = 0;
  std::size_t neither = 0;
  /// McNemar's exact test (two-sided): p = min(1, 2 P[X <= min(a_only, b_only)]),
  /// X ~ Binomial(a_only + b_only, 1/2); 1 without discordant pairs.
  double mcnemar_p = 1.0;
  /// rate(a) - rate(b) with its paired percentile-bootstrap interval (the
  /// crowds resampled with replacement, each keeping its pair); nullopt without pairs.
  std::optional<Interval> difference;
};

/// McNemar's exact two-sided p-value of b and c discordant pairs.
double mcnemar_exact_p(std::size_t b, std::size_t c);

/// The paired comparison of a and b (same length; throws std::invalid_argument otherwise).
PairedComparison compare_paired(const std::vector<bool>& a, const std::vector<bool>& b, std::uint64_t seed,
                                int resamples = kBootstrapResamples);

}  // namespace safewalk::sim
