// Seeded random problems: the fast solver agrees with the cascade reference
// (Algorithm 1) on every level's violation norm, and the optimality
// conditions recomputed from the data hold at its solution.
#include "safewalk/solver/lexls.hpp"
#include "support/kkt_check.hpp"
#include "support/random_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace sw = safewalk::solver;
using sw::testing::kkt_residual;
using sw::testing::problem_scale;
using sw::testing::random_problem;

namespace {

constexpr double kNormTolerance = 1e-7;  // relative to the problem's scale
constexpr double kKktTolerance = 1e-6;   // relative stationarity residual
constexpr double kPrimalTolerance = 1e-7;  // Info::primal_residual of a solved problem (per row norm)

void expect_agreement(const sw::Problem& pb, unsigned seed, double regularization, double identification) {
  sw::Settings settings;
  settings.regularization = regularization;
  settings.identification_weight = identification;
  sw::LexLsSolver fast(settings);
  sw::CascadeSolver reference(settings);
  const sw::Result& a = fast.solve(pb);
  const sw::Result& b = reference.solve(pb);
  ASSERT_EQ(a.info.status, sw::Status::Solved) << "seed " << seed;
  ASSERT_EQ(b.info.status, sw::Status::Solved) << "seed " << seed;
  ASSERT_EQ(a.squared_norm.size(), pb.levels.size());
  const double scale = problem_scale(pb);
  for (std::size_t k = 0; k < pb.levels.size(); ++k) {
    EXPECT_NEAR(std::sqrt(a.squared_norm[k]), std::sqrt(b.squared_norm[k]), kNormTolerance * scale)
        << "seed " << seed << " level " << k << " n " << pb.num_variables << " of " << pb.levels.size();
  }
  EXPECT_LE(kkt_residual(pb, a.x, regularization), kKktTolerance) << "seed " << seed;
  if (regularization > 0.0) {
    // Damping makes the solution unique: x itself agrees.
    EXPECT_LE((a.x - b.x).norm(), 1e-6 * scale * (1.0 + b.x.norm())) << "seed " << seed;
  }
}

void expect_agreement(unsigned seed, double regularization, const sw::testing::RandomProblemOptions& opt = {}) {
  expect_agreement(random_problem(seed, opt), seed, regularization, sw::Settings{}.identification_weight);
}

}  // namespace

TEST(solver_random, AgreesWithCascadeReference) {
  for (unsigned seed = 1; seed <= 300; ++seed) expect_agreement(seed, 0.0);
}

TEST(solver_random, AgreesWithCascadeReferenceWithRegularization) {
  for (unsigned seed = 1001; seed <= 1100; ++seed) expect_agreement(seed, 1e-2);
}

TEST(solver_random, LargeProblems) {
  sw::testing::RandomProblemOptions opt;
  opt.min_variables = 40;
  opt.max_variables = 80;
  for (unsigned seed = 5001; seed <= 5020; ++seed) expect_agreement(seed, 0.0, opt);
}

// Hierarchy-1-shaped problems (constraints, then an all-equality objective)
// start with the identification phase: with and without it (and with the
// damping level, which makes single-level problems two-level), the optimum
// is the reference's.
TEST(solver_random, TwoLevelProblemsWithAndWithoutIdentification) {
  for (unsigned seed = 7001; seed <= 7200; ++seed) {
    const sw::Problem pb = sw::testing::random_two_level_problem(seed);
    expect_agreement(pb, seed, 0.0, 1e-6);
    expect_agreement(pb, seed, 0.0, 0.0);
    expect_agreement(pb, seed, 0.0, 1e-2);
  }
  sw::testing::RandomProblemOptions large;
  large.min_variables = 30;
  large.max_variables = 60;
  for (unsigned seed = 7301; seed <= 7320; ++seed)
    expect_agreement(sw::testing::random_two_level_problem(seed, large), seed, 0.0, 1e-6);
  sw::testing::RandomProblemOptions one;
  one.max_levels = 1;
  for (unsigned seed = 7401; seed <= 7500; ++seed) expect_agreement(random_problem(seed, one), seed, 1e-2, 1e-6);
}

// From a perturbed problem's solution (x and active set), the same optimum.
TEST(solver_random, TwoLevelProblemsWarmStartedAgree) {
  for (unsigned seed = 7601; seed <= 7700; ++seed) {
    const sw::Problem pb = sw::testing::random_two_level_problem(seed);
    sw::Problem moved = pb;
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, 1e-2);
    for (auto& L : moved.levels)
      for (int i = 0; i < L.lb.size(); ++i) {
        const double d = gauss(rng);
        if (std::isfinite(L.lb[i])) L.lb[i] += d;
        if (std::isfinite(L.ub[i])) L.ub[i] += d;
      }
    sw::LexLsSolver warm, reference_solver(sw::Settings{});
    const sw::Result first = warm.solve(moved);
    ASSERT_EQ(first.info.status, sw::Status::Solved) << "seed " << seed;
    const sw::Result& a = warm.solve(pb, sw::WarmStart{&first.active_set, &first.x});
    sw::CascadeSolver reference;
    const sw::Result& b = reference.solve(pb);
    ASSERT_EQ(a.info.status, sw::Status::Solved) << "seed " << seed;
    const double scale = problem_scale(pb);
    for (std::size_t k = 0; k < pb.levels.size(); ++k)
      EXPECT_NEAR(std::sqrt(a.squared_norm[k]), std::sqrt(b.squared_norm[k]), kNormTolerance * scale)
          << "seed " << seed << " level " << k;
    EXPECT_LE(kkt_residual(pb, a.x, 0.0), kKktTolerance) << "seed " << seed;
  }
}

// Warm-started from its own answer, a two-level problem is certified (one
// batch factorization, no active-set change) and keeps the reference's
// optimum; with rows of that answer's active set released (a wrong guess the
// certification sees with a consistent x), the optimum is still the
// reference's: a wrong set is never certified.
TEST(solver_random, TwoLevelProblemsCertifiedFromTheirOwnAnswerOnly) {
  int certified = 0, total = 0, wrong_tried = 0;
  for (unsigned seed = 7801; seed <= 7900; ++seed) {
    const sw::Problem pb = sw::testing::random_two_level_problem(seed);
    sw::LexLsSolver solver;
    const sw::Result cold = solver.solve(pb);
    ASSERT_EQ(cold.info.status, sw::Status::Solved) << "seed " << seed;
    sw::CascadeSolver reference;
    const sw::Result& b = reference.solve(pb);
    const double scale = problem_scale(pb);
    const sw::Result exact = solver.solve(pb, sw::WarmStart{&cold.active_set, &cold.x});
    ASSERT_EQ(exact.info.status, sw::Status::Solved) << "seed " << seed;
    ++total;
    if (exact.info.iterations == 1 && exact.info.active_set_changes == 0) ++certified;
    for (std::size_t k = 0; k < pb.levels.size(); ++k)
      EXPECT_NEAR(std::sqrt(exact.squared_norm[k]), std::sqrt(b.squared_norm[k]), kNormTolerance * scale)
          << "seed " << seed << " level " << k;
    // release every third held row of the first level
    sw::ActiveSet wrong = cold.active_set;
    int released = 0, held = 0;
    for (auto& bnd : wrong.rows[0])
      if (bnd == sw::Bound::Lower || bnd == sw::Bound::Upper)
        if (held++ % 3 == 0) {
          bnd = sw::Bound::Inactive;
          ++released;
        }
    if (released == 0) continue;
    ++wrong_tried;
    const sw::Result& a = solver.solve(pb, sw::WarmStart{&wrong, &cold.x});
    ASSERT_EQ(a.info.status, sw::Status::Solved) << "seed " << seed;
    for (std::size_t k = 0; k < pb.levels.size(); ++k)
      EXPECT_NEAR(std::sqrt(a.squared_norm[k]), std::sqrt(b.squared_norm[k]), kNormTolerance * scale)
          << "seed " << seed << " level " << k << " (" << released << " rows released)";
    EXPECT_LE(kkt_residual(pb, a.x, 0.0), kKktTolerance) << "seed " << seed;
  }
  EXPECT_GE(certified, total * 8 / 10) << certified << " of " << total << " exact guesses certified";
  EXPECT_GE(wrong_tried, 50);
}

TEST(solver_random, ZeroVariables) {
  sw::Problem pb;
  pb.num_variables = 0;
  sw::Level L;
  L.A.resize(3, 0);
  L.lb = Eigen::Vector3d(-1.0, 2.0, -sw::kInfinity);
  L.ub = Eigen::Vector3d(1.0, 2.0, -3.0);
  pb.levels.push_back(L);
  pb.levels.push_back(sw::Level{});
  sw::LexLsSolver fast;
  const sw::Result& r = fast.solve(pb);
  ASSERT_EQ(r.info.status, sw::Status::Solved);
  EXPECT_EQ(r.x.size(), 0);
  EXPECT_DOUBLE_EQ(r.squared_norm[0], 4.0 + 9.0);  // rows 2 (0 vs 2) and 3 (0 vs <= -3)
  EXPECT_DOUBLE_EQ(r.squared_norm[1], 0.0);
}

TEST(solver_random, Deterministic) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const sw::Problem pb = random_problem(seed);
    sw::LexLsSolver s1, s2;
    const Eigen::VectorXd x1 = s1.solve(pb).x;
    s1.solve(random_problem(seed + 777));  // different history in between
    const Eigen::VectorXd x2 = s1.solve(pb).x;
    const Eigen::VectorXd x3 = s2.solve(pb).x;
    ASSERT_EQ(x1.size(), x2.size());
    EXPECT_EQ(0, std::memcmp(x1.data(), x2.data(), sizeof(double) * x1.size())) << "seed " << seed;
    EXPECT_EQ(0, std::memcmp(x1.data(), x3.data(), sizeof(double) * x1.size())) << "seed " << seed;
  }
}

// Info's residuals of the returned point: small where the solve finished
// (and where the independent check of the optimality conditions agrees),
// cold, with the damping level, two-level with the identification phase,
// and certified from the problem's own answer.
TEST(solver_random, ResidualsAreSmallAtSolvedProblems) {
  auto expect_small = [](const sw::Problem& pb, const sw::Result& r, double regularization, unsigned seed) {
    ASSERT_EQ(r.info.status, sw::Status::Solved) << "seed " << seed;
    EXPECT_LE(r.info.primal_residual, kPrimalTolerance) << "seed " << seed;
    EXPECT_LE(r.info.kkt_residual, kKktTolerance) << "seed " << seed;
    EXPECT_LE(kkt_residual(pb, r.x, regularization), kKktTolerance) << "seed " << seed;
  };
  for (unsigned seed = 1; seed <= 150; ++seed) {
    const sw::Problem pb = random_problem(seed);
    sw::LexLsSolver fast;
    expect_small(pb, fast.solve(pb), 0.0, seed);
    sw::Settings damped;
    damped.regularization = 1e-2;
    sw::LexLsSolver fast_damped(damped);
    expect_small(pb, fast_damped.solve(pb), 1e-2, seed);
  }
  for (unsigned seed = 7001; seed <= 7100; ++seed) {
    const sw::Problem pb = sw::testing::random_two_level_problem(seed);
    sw::LexLsSolver fast;
    const sw::Result cold = fast.solve(pb);
    expect_small(pb, cold, 0.0, seed);
    const sw::Result& warm = fast.solve(pb, sw::WarmStart{&cold.active_set, &cold.x});
    expect_small(pb, warm, 0.0, seed);
  }
}

// A solve stopped after one iteration (the identification phase off, so that
// the cascade's first level is interrupted) returns a point that is not
// optimal: where the independent check says so, the KKT residual says so too.
TEST(solver_random, ResidualsAreLargeAtUnfinishedSolves) {
  constexpr double kFarFromOptimal = 1e-3;
  int unfinished = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    const sw::Problem pb = random_problem(seed);
    sw::Settings settings;
    settings.max_iterations = 1;
    settings.identification_weight = 0.0;
    sw::LexLsSolver fast(settings);
    const sw::Result& r = fast.solve(pb);
    if (r.info.status != sw::Status::MaxIterations) continue;
    const double independent = kkt_residual(pb, r.x, 0.0);
    if (independent <= kFarFromOptimal) continue;
    ++unfinished;
    EXPECT_GT(r.info.kkt_residual, 0.1 * independent) << "seed " << seed << " (independent check " << independent << ")";
  }
  EXPECT_GE(unfinished, 50);
}
