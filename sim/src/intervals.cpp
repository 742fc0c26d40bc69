#include "safewalk/sim/intervals.hpp"

#include "safewalk/sim/crowd.hpp"
#include "safewalk/sim/stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace safewalk::sim {

namespace {

constexpr double kLowPercentile = 2.5;    // a two-sided 95% percentile interval
constexpr double kHighPercentile = 97.5;

// An index uniform in [0, n) from one draw.
std::size_t draw_index(PortableRng& rng, std::size_t n) {
  const auto i = static_cast<std::size_t>(rng.uniform01() * static_cast<double>(n));
  return std::min(i, n - 1);
}

Interval percentile_interval(double estimate, std::vector<double> replicates) {
  Interval out;
  out.estimate = estimate;
  out.low = *percentile(replicates, kLowPercentile);
  out.high = *percentile(std::move(replicates), kHighPercentile);
  return out;
}

}  // namespace

std::optional<Interval> wilson_interval(std::size_t k, std::size_t n, double z) {
  if (k > n) throw std::invalid_argument("wilson_interval: more successes than trials");
  if (n == 0) return std::nullopt;
  const double kd = static_cast<double>(k), nd = static_cast<double>(n), z2 = z * z;
  const double centre = (kd + z2 / 2.0) / (nd + z2);
  const double half = z / (nd + z2) * std::sqrt(kd * (nd - kd) / nd + z2 / 4.0);
  Interval out;
  out.estimate = kd / nd;
  out.low = std::max(0.0, centre - half);
  out.high = std::min(1.0, centre + half);
  return out;
}

std::optional<Interval> bootstrap_median_interval(const std::vector<double>& values, std::uint64_t seed,
                                                  int resamples) {
  if (values.empty()) return std::nullopt;
  PortableRng rng(seed);
  std::vector<double> sample(values.size()), medians;
  medians.reserve(static_cast<std::size_t>(std::max(0, resamples)));
  for (int b = 0; b < resamples; ++b) {
    for (auto& v : sample) v = values[draw_index(rng, values.size())];
    medians.push_back(*median(sample));
  }
  if (medians.empty()) medians.push_back(*median(values));
  return percentile_interval(*median(values), std::move(medians));
}

double mcnemar_exact_p(std::size_t b, std::size_t c) {
  const std::size_t n = b + c;
  if (n == 0) return 1.0;
  const std::size_t m = std::min(b, c);
  // P[X <= m] for X ~ Binomial(n, 1/2), the terms in logs (n may be large).
  double tail = 0.0;
  for (std::size_t i = 0; i <= m; ++i)
    tail += std::exp(std::lgamma(static_cast<double>(n) + 1.0) - std::lgamma(static_cast<double>(i) + 1.0) -
                     std::lgamma(static_cast<double>(n - i) + 1.0) - static_cast<double>(n) * std::log(2.0));
  return std::min(1.0, 2.0 * tail);
}

PairedComparison compare_paired(const std::vector<bool>& a, const std::vector<bool>& b, std::uint64_t seed,
                                int resamples) {
  if (a.size() != b.size()) throw std::invalid_argument("compare_paired: the two series differ in length");
  PairedComparison out;
  out.pairs = a.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] && b[i]) ++out.both;
    else if (a[i]) ++out.a_only;
    else if (b[i]) ++out.b_only;
    else ++out.neither;
  }
  out.mcnemar_p = mcnemar_exact_p(out.a_only, out.b_only);
  if (a.empty()) return out;
  // The difference of the rates of a resample is that of its discordant pairs.
  auto difference = [&](const std::vector<std::size_t>* pick) {
    long long d = 0;
    for (std::size_t j = 0; j < a.size(); ++j) {
      const std::size_t i = pick ? (*pick)[j] : j;
      d += static_cast<int>(a[i]) - static_cast<int>(b[i]);
    }
    return static_cast<double>(d) / static_cast<double>(a.size());
  };
  PortableRng rng(seed);
  std::vector<std::size_t> pick(a.size());
  std::vector<double> replicates;
  replicates.reserve(static_cast<std::size_t>(std::max(0, resamples)));
  for (int r = 0; r < resamples; ++r) {
    for (auto& i : pick) i = draw_index(rng, a.size());
    replicates.push_back(difference(&pick));
  }
  if (replicates.empty()) replicates.push_back(difference(nullptr));
  out.difference = percentile_interval(difference(nullptr), std::move(replicates));
  return out;
}

}  // namespace safewalk::sim
