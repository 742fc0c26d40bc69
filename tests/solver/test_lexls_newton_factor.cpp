// The identification phase's Cholesky factor, updated by the rows entering
// and leaving S instead of refactorized at every Newton step: on two-level
// problems (cold, from their own answer, from it slightly moved, from a
// wrong set) the optimum of every level is the reference cascade's and the
// optimality conditions recomputed from the data hold; the update path runs
// (Info::newton_factor_updates), and on problems whose constraint rows span
// eight orders of magnitude a downdate loses the factor, which is then
// refactorized (Info::newton_factor_losses) with the same optimum.
#include "safewalk/solver/lexls.hpp"
#include "support/kkt_check.hpp"
#include "support/random_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace sw = safewalk::solver;
using sw::testing::kkt_residual;
using sw::testing::problem_scale;

namespace {

constexpr double kLevelTolerance = 1e-9;  // every level's violation norm, relative to the problem's scale
constexpr double kKktTolerance = 1e-6;    // relative stationarity residual (independent check)
constexpr double kMoveSigma = 1e-3;       // the bounds' move of a nearly exact guess
constexpr int kWrongRows = 3;             // rows of the own answer's set changed: a wrong guess

struct Counters {
  int solves = 0, factorizations = 0, updates = 0, losses = 0;
  void add(const sw::Info& info) {
    ++solves;
    factorizations += info.newton_factorizations;
    updates += info.newton_factor_updates;
    losses += info.newton_factor_losses;
  }
};

// The level norms of r against the cascade's, and the KKT conditions at r.x.
void expect_reference_optimum(const sw::Problem& pb, const sw::Result& r, const std::string& what) {
  ASSERT_EQ(r.info.status, sw::Status::Solved) << what;
  sw::CascadeSolver reference;
  const sw::Result& b = reference.solve(pb);
  ASSERT_EQ(b.info.status, sw::Status::Solved) << what;
  const double scale = problem_scale(pb);
  for (std::size_t k = 0; k < pb.levels.size(); ++k)
    EXPECT_NEAR(std::sqrt(r.squared_norm[k]), std::sqrt(b.squared_norm[k]), kLevelTolerance * scale)
        << what << " level " << k;
  EXPECT_LE(kkt_residual(pb, r.x, 0.0), kKktTolerance) << what;
}

// The problem with its bounds moved by N(0, sigma) (a nearby period's problem).
sw::Problem moved(const sw::Problem& pb, unsigned seed, double sigma) {
  sw::Problem out = pb;
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, sigma);
  for (auto& L : out.levels)
    for (int i = 0; i < L.lb.size(); ++i) {
      const double d = gauss(rng);
      if (std::isfinite(L.lb[i])) L.lb[i] += d;
      if (std::isfinite(L.ub[i])) L.ub[i] += d;
    }
  return out;
}

// Cold, exact, nearly exact and wrong starts of pb, each against the cascade.
void solve_from_every_start(const sw::Problem& pb, unsigned seed, Counters& c) {
  sw::LexLsSolver solver;
  const std::string tag = "seed " + std::to_string(seed);
  const sw::Result own = solver.solve(pb);
  c.add(own.info);
  expect_reference_optimum(pb, own, tag + " cold");
  // exact: the problem's own answer
  c.add(solver.solve(pb, sw::WarmStart{&own.active_set, &own.x}).info);
  expect_reference_optimum(pb, solver.result(), tag + " exact guess");
  // nearly exact: the answer of the problem with its bounds moved
  const sw::Problem near = moved(pb, seed, kMoveSigma);
  const sw::Result near_answer = sw::LexLsSolver().solve(near);
  c.add(solver.solve(pb, sw::WarmStart{&near_answer.active_set, &near_answer.x}).info);
  expect_reference_optimum(pb, solver.result(), tag + " nearly exact guess");
  // wrong: the own answer's set with rows changed, at the moved problem's x
  std::mt19937 rng(seed);
  const sw::ActiveSet wrong = sw::testing::flip_rows(pb, own.active_set, kWrongRows, rng);
  c.add(solver.solve(pb, sw::WarmStart{&wrong, &near_answer.x}).info);
  expect_reference_optimum(pb, solver.result(), tag + " wrong guess");
}

}  // namespace

TEST(solver_newton_factor, TwoLevelProblemsFromEveryStartAgreeWithTheCascade) {
  Counters c;
  for (unsigned seed = 9001; seed <= 9150; ++seed) solve_from_every_start(sw::testing::random_two_level_problem(seed), seed, c);
  sw::testing::RandomProblemOptions large;
  large.min_variables = 30;
  large.max_variables = 60;
  for (unsigned seed = 9201; seed <= 9230; ++seed)
    solve_from_every_start(sw::testing::random_two_level_problem(seed, large), seed, c);
  // the phase ran, and mostly on the factor's updates
  EXPECT_GT(c.factorizations, 0);
  EXPECT_GT(c.updates, c.factorizations);
  std::printf("%d solves: %d factorizations, %d factor updates, %d lost factors\n", c.solves, c.factorizations,
              c.updates, c.losses);
}

// A constraint row of norm 1e5 among 200 of norm 1 (the objective's weight
// eps is relative to their mean squared norm: eps ~ 50 against the row's
// 1e10): the guess holds it at its bound, the first Newton step leaves it
// inside, and its downdate at the next step cancels the pivot to 7e-5 of its
// value, below the floor (1e-4): the factor is recomputed. The optimum is the
// objective's point, which satisfies every constraint.
TEST(solver_newton_factor, LostFactorIsRefactorizedWithTheSameOptimum) {
  constexpr int kSmallRows = 200;
  constexpr double kLargeNorm = 1e5;
  const Eigen::Vector3d target(-1.0, 2.0, 3.0);
  sw::Problem pb;
  pb.num_variables = 3;
  sw::Level cons;
  cons.A = Eigen::MatrixXd::Zero(kSmallRows + 1, 3);
  cons.lb = Eigen::VectorXd::Constant(kSmallRows + 1, -sw::kInfinity);
  cons.ub = Eigen::VectorXd::Constant(kSmallRows + 1, 1000.0);
  cons.A(0, 0) = kLargeNorm;  // x0 <= 0
  cons.ub[0] = 0.0;
  for (int r = 1; r <= kSmallRows; ++r) cons.A(r, 1 + r % 2) = 1.0;  // x1, x2 <= 1000
  sw::Level obj;
  obj.A = Eigen::MatrixXd::Identity(3, 3);
  obj.lb = target;
  obj.ub = target;
  pb.levels = {cons, obj};
  sw::ActiveSet guess;
  guess.rows = {std::vector<sw::Bound>(kSmallRows + 1, sw::Bound::Inactive), std::vector<sw::Bound>(3, sw::Bound::Equality)};
  guess.bounds = {{}, {}};
  guess.rows[0][0] = sw::Bound::Upper;  // at its bound at x = 0
  guess.rows[0][1] = sw::Bound::Upper;  // off its bound at x = 0: the guess is not certified
  sw::LexLsSolver solver;
  const sw::Result& r = solver.solve(pb, sw::WarmStart{&guess, nullptr});
  ASSERT_EQ(r.info.status, sw::Status::Solved);
  EXPECT_GE(r.info.newton_factor_losses, 1);
  EXPECT_GE(r.info.newton_factor_updates, 1);
  EXPECT_LE((r.x - target).norm(), 1e-12 * target.norm());
  for (double v : r.squared_norm) EXPECT_EQ(v, 0.0);
  expect_reference_optimum(pb, r, "lost factor");
  std::printf("factorizations %d, updates %d, lost %d, iterations %d\n", r.info.newton_factorizations,
              r.info.newton_factor_updates, r.info.newton_factor_losses, r.info.iterations);
}
