// Intervals and paired tests (safewalk/sim/intervals.hpp) against closed-form
// values from the literature and independent computations: Wilson intervals
// of Newcombe (1998) and of the closed form, McNemar's exact p from the
// binomial distribution, the bootstrap's coverage of a known median, the
// paired bootstrap against the normal approximation of a paired difference.
#include "safewalk/sim/intervals.hpp"

#include "safewalk/sim/crowd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

using namespace safewalk::sim;

namespace {

constexpr double kPrinted = 5e-5;  // the literature's values have 4 decimals

// P[X <= m], X ~ Binomial(n, 1/2), by exact products (an independent computation).
double binomial_half_cdf(int n, int m) {
  long double term = std::pow(0.5L, n), sum = 0.0L;  // C(n, 0) / 2^n
  for (int i = 0; i <= m; ++i) {
    sum += term;
    term = term * (n - i) / (i + 1);
  }
  return static_cast<double>(sum);
}

}  // namespace

TEST(Intervals, WilsonMatchesTheClosedFormValuesOfTheLiterature) {
  struct Case { std::size_t k, n; double low, high; };
  // Wilson score intervals at 95% (e.g. Newcombe, Stat. Med. 17 (1998), table I: 81/263, 15/148, 0/20, 1/29).
  for (const Case c : {Case{0, 10, 0.0, 0.2775}, Case{5, 10, 0.2366, 0.7634}, Case{50, 100, 0.4038, 0.5962},
                       Case{1, 10, 0.0179, 0.4042}, Case{81, 263, 0.2553, 0.3662}, Case{15, 148, 0.0624, 0.1605},
                       Case{0, 20, 0.0, 0.1611}, Case{1, 29, 0.0061, 0.1718}, Case{10, 10, 0.7225, 1.0}}) {
    const auto i = wilson_interval(c.k, c.n);
    ASSERT_TRUE(i.has_value());
    EXPECT_NEAR(i->low, c.low, kPrinted) << c.k << "/" << c.n;
    EXPECT_NEAR(i->high, c.high, kPrinted) << c.k << "/" << c.n;
    EXPECT_DOUBLE_EQ(i->estimate, static_cast<double>(c.k) / static_cast<double>(c.n));
  }
  EXPECT_FALSE(wilson_interval(0, 0).has_value());
  EXPECT_THROW(wilson_interval(3, 2), std::invalid_argument);
}

TEST(Intervals, WilsonIsTheSetOfRatesTheScoreTestDoesNotReject) {
  // At the bounds p the score statistic |k/n - p| / sqrt(p (1 - p) / n) equals z.
  for (std::size_t k : {3u, 19u, 44u, 97u}) {
    const auto i = wilson_interval(k, 100);
    for (double p : {i->low, i->high}) {
      const double z = std::abs(static_cast<double>(k) / 100.0 - p) / std::sqrt(p * (1.0 - p) / 100.0);
      EXPECT_NEAR(z, kZ95, 1e-9) << k;
    }
  }
}

TEST(Intervals, McNemarExactIsTheTwoSidedBinomialTail) {
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(0, 0), 1.0);
  EXPECT_NEAR(mcnemar_exact_p(0, 6), 2.0 / 64.0, 1e-12);
  EXPECT_NEAR(mcnemar_exact_p(9, 1), 2.0 * 11.0 / 1024.0, 1e-12);
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(5, 5), 1.0);
  for (auto [b, c] : {std::pair<int, int>{3, 17}, {30, 60}, {2, 40}, {120, 150}})
    EXPECT_NEAR(mcnemar_exact_p(b, c), std::min(1.0, 2.0 * binomial_half_cdf(b + c, std::min(b, c))), 1e-10)
        << b << " " << c;
  EXPECT_DOUBLE_EQ(mcnemar_exact_p(4, 7), mcnemar_exact_p(7, 4));
}

TEST(Intervals, BootstrapMedianCoversTheTrueMedianAtAboutItsLevel) {
  // Samples of 61 from the exponential distribution of rate 1 (median ln 2).
  constexpr int kTrials = 200, kSize = 61;
  const double true_median = std::log(2.0);
  PortableRng data(20260101);
  int covered = 0;
  for (int t = 0; t < kTrials; ++t) {
    std::vector<double> sample(kSize);
    for (auto& v : sample) v = -std::log(1.0 - data.uniform01());
    const auto i = bootstrap_median_interval(sample, derive_seed(7, static_cast<std::uint64_t>(t)));
    ASSERT_TRUE(i.has_value());
    EXPECT_LE(i->low, i->estimate);
    EXPECT_GE(i->high, i->estimate);
    if (i->low <= true_median && true_median <= i->high) ++covered;
  }
  // 95% nominal; 200 trials give a binomial spread of about +-3 points.
  EXPECT_GE(covered, static_cast<int>(0.88 * kTrials));
  EXPECT_LE(covered, static_cast<int>(0.995 * kTrials));
}

TEST(Intervals, BootstrapIsDeterministicGivenItsSeed) {
  const std::vector<double> v{0.3, 1.2, 0.7, 2.5, 0.1, 0.9, 1.8, 0.4};
  const auto a = bootstrap_median_interval(v, 42), b = bootstrap_median_interval(v, 42);
  EXPECT_EQ(a->low, b->low);
  EXPECT_EQ(a->high, b->high);
  EXPECT_DOUBLE_EQ(a->estimate, 0.8);  // (0.7 + 0.9) / 2
  EXPECT_FALSE(bootstrap_median_interval({}, 1).has_value());
  const auto one = bootstrap_median_interval({2.0}, 1);
  EXPECT_EQ(one->low, 2.0);
  EXPECT_EQ(one->high, 2.0);
}

TEST(Intervals, PairedComparisonCountsAndItsBootstrapMatchesTheNormalApproximation) {
  // 100 crowds: 10 where only a failed, 30 where only b did, 5 both.
  std::vector<bool> a(100, false), b(100, false);
  for (int i = 0; i < 10; ++i) a[i] = true;
  for (int i = 10; i < 40; ++i) b[i] = true;
  for (int i = 40; i < 45; ++i) a[i] = b[i] = true;
  const PairedComparison c = compare_paired(a, b, 3);
  EXPECT_EQ(c.pairs, 100u);
  EXPECT_EQ(c.a_only, 10u);
  EXPECT_EQ(c.b_only, 30u);
  EXPECT_EQ(c.both, 5u);
  EXPECT_EQ(c.neither, 55u);
  EXPECT_DOUBLE_EQ(c.mcnemar_p, mcnemar_exact_p(10, 30));
  ASSERT_TRUE(c.difference.has_value());
  EXPECT_DOUBLE_EQ(c.difference->estimate, -0.2);
  // Var(d_i) = (b + c)/n - d^2 with d_i in {-1, 0, 1}: SE = sqrt(0.4 - 0.04) / 10 = 0.06.
  const double se = std::sqrt(0.4 - 0.04) / 10.0;
  EXPECT_NEAR(c.difference->low, -0.2 - kZ95 * se, 0.02);
  EXPECT_NEAR(c.difference->high, -0.2 + kZ95 * se, 0.02);
  // Identical outcomes: no difference, and no doubt about it.
  const PairedComparison same = compare_paired(a, a, 3);
  EXPECT_EQ(same.difference->low, 0.0);
  EXPECT_EQ(same.difference->high, 0.0);
  EXPECT_DOUBLE_EQ(same.mcnemar_p, 1.0);
  EXPECT_THROW(compare_paired(a, std::vector<bool>(3), 3), std::invalid_argument);
}
