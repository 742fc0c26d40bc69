// Warm start: re-solving a perturbed problem from the previous active set
// (and x) takes fewer active-set changes than a cold solve, on families of
// problems; the warm-started answer is the same lexicographic optimum.
#include "safewalk/solver/lexls.hpp"
#include "support/kkt_check.hpp"
#include "support/random_problems.hpp"
#include "support/walking_mpc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sw = safewalk::solver;

namespace {

void expect_same_norms(const sw::Result& a, const sw::Result& b, double scale, const std::string& what) {
  ASSERT_EQ(a.squared_norm.size(), b.squared_norm.size());
  for (std::size_t k = 0; k < a.squared_norm.size(); ++k)
    EXPECT_NEAR(std::sqrt(a.squared_norm[k]), std::sqrt(b.squared_norm[k]), 1e-7 * scale) << what << " level " << k;
}

}  // namespace

TEST(solver_warm_start, PerturbedRandomProblems) {
  sw::testing::RandomProblemOptions opt;
  opt.min_variables = 10;
  opt.max_variables = 40;
  int total_cold = 0, total_warm = 0, members = 0;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    const sw::Problem pb = sw::testing::random_problem(seed, opt);
    sw::LexLsSolver solver;
    const sw::Result first = solver.solve(pb);
    ASSERT_EQ(first.info.status, sw::Status::Solved);
    // Perturb the bounds slightly.
    sw::Problem perturbed = pb;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1e-3, 1e-3);
    for (sw::Level& L : perturbed.levels)
      for (int r = 0; r < L.lb.size(); ++r) {
        const double d = u(rng);
        if (std::isfinite(L.lb[r])) L.lb[r] += d;
        if (std::isfinite(L.ub[r])) L.ub[r] += d;
      }
    const sw::Result cold = solver.solve(perturbed);
    const sw::Result warm = solver.solve(perturbed, {&first.active_set, &first.x});
    ASSERT_EQ(warm.info.status, sw::Status::Solved);
    expect_same_norms(cold, warm, sw::testing::problem_scale(pb), "seed " + std::to_string(seed));
    if (cold.info.active_set_changes == 0) continue;
    ++members;
    total_cold += cold.info.active_set_changes;
    total_warm += warm.info.active_set_changes;
    EXPECT_LE(warm.info.active_set_changes, cold.info.active_set_changes) << "seed " << seed;
  }
  EXPECT_GE(members, 30);
  EXPECT_LT(total_warm * 3, total_cold) << "warm " << total_warm << " cold " << total_cold;
}

TEST(solver_warm_start, WalkingMpcShiftedGuess) {
  for (bool hot : {false, true}) {
    sw::testing::WalkingMpcOptions o;
    o.hierarchy_of_time = hot;
    sw::testing::WalkingMpc mpc(o);
    sw::Problem pb;
    sw::LexLsSolver warm_solver, cold_solver;
    Eigen::VectorXd x_guess;
    sw::ActiveSet as_guess;
    int total_cold = 0, total_warm = 0, fewer = 0, periods = 0, unsolved = 0;
    for (int k = 0; k < 40; ++k) {
      mpc.build(pb);
      const sw::Result& cold = cold_solver.solve(pb);
      sw::WarmStart ws;
      if (k > 0) ws = {&as_guess, &x_guess};
      const sw::Result& warm = warm_solver.solve(pb, ws);
      ASSERT_EQ(cold.info.status, sw::Status::Solved) << "period " << k;
      if (warm.info.status != sw::Status::Solved) {
        // Known limitation (docs/solver.md): rare cycling among degenerate
        // working sets in the 20-level hierarchy; the best iterate is flagged.
        EXPECT_TRUE(hot) << "period " << k << ": " << sw::to_string(warm.info.status);
        EXPECT_EQ(warm.info.status, sw::Status::MaxIterations);
        ++unsolved;
        mpc.shift(cold.x, cold.active_set, x_guess, as_guess);
        mpc.advance(cold.x);
        continue;
      }
      // Both are lexicographic optima by the recomputed optimality conditions.
      EXPECT_LE(sw::testing::kkt_residual(pb, warm.x), 1e-6) << "period " << k;
      EXPECT_LE(sw::testing::kkt_residual(pb, cold.x), 1e-6) << "period " << k;
      if (!hot) expect_same_norms(cold, warm, 10.0, "period " + std::to_string(k));
      if (k >= 5) {  // after the start-up transient
        ++periods;
        total_cold += cold.info.active_set_changes;
        total_warm += warm.info.active_set_changes;
        fewer += warm.info.active_set_changes < cold.info.active_set_changes;
      }
      mpc.shift(warm.x, warm.active_set, x_guess, as_guess);
      mpc.advance(warm.x);
    }
    EXPECT_LE(unsolved, 2);
    EXPECT_GE(fewer, periods * 9 / 10) << (hot ? "hierarchy" : "two levels");
    EXPECT_LT(total_warm * 2, total_cold) << (hot ? "hierarchy" : "two levels");
  }
}

TEST(solver_warm_start, BadGuessIsRepaired) {
  const sw::Problem pb = sw::testing::random_problem(7);
  sw::LexLsSolver solver;
  const sw::Result cold = solver.solve(pb);
  sw::ActiveSet junk;
  junk.rows.assign(pb.levels.size() + 3, std::vector<sw::Bound>(2, sw::Bound::Upper));  // wrong shape
  Eigen::VectorXd wrong_x = Eigen::VectorXd::Constant(pb.num_variables + 1, 1.0);
  const sw::Result warm = solver.solve(pb, {&junk, &wrong_x});
  ASSERT_EQ(warm.info.status, sw::Status::Solved);
  expect_same_norms(cold, warm, sw::testing::problem_scale(pb), "junk guess");
}

// The identification phase of two-level problems (Settings::identification_weight):
// on the closed-loop walking MPC (Hierarchy 1), cold solves with it take far
// fewer iterations than without, and reach the same optimum.
TEST(solver_warm_start, IdentificationPhaseShortensColdMpcSolves) {
  sw::testing::WalkingMpcOptions o;
  sw::testing::WalkingMpc mpc(o);
  sw::Settings off;
  off.identification_weight = 0.0;
  sw::LexLsSolver with_phase, without_phase(off);
  sw::Problem pb;
  long it_with = 0, it_without = 0;
  for (int k = 0; k < 40; ++k) {
    mpc.build(pb);
    const sw::Result& a = with_phase.solve(pb);
    const sw::Result& b = without_phase.solve(pb);
    ASSERT_EQ(a.info.status, sw::Status::Solved) << "period " << k;
    ASSERT_EQ(b.info.status, sw::Status::Solved) << "period " << k;
    EXPECT_LE(sw::testing::kkt_residual(pb, a.x), 1e-6) << "period " << k;
    expect_same_norms(a, b, 10.0, "period " + std::to_string(k));
    it_with += a.info.iterations;
    it_without += b.info.iterations;
    mpc.advance(b.x);
  }
  EXPECT_LT(it_with * 10, it_without * 7) << it_with << " vs " << it_without;
}

// Certification of many-level guesses: random problems of three to eight
// levels warm-started from their own answer (exact), from it with two rows
// changed (nearly exact) and from a random set at x = 0 (wrong) reach the
// cascade reference's optimum; exact guesses of non-degenerate problems are
// certified in one pass (no active-set change).
TEST(solver_warm_start, ManyLevelGuessesExactNearlyExactAndWrong) {
  sw::testing::RandomProblemOptions opt;
  opt.min_variables = 4;
  opt.max_variables = 30;
  opt.max_levels = 8;
  int many = 0, certified = 0;
  for (unsigned seed = 1; seed <= 150; ++seed) {
    const sw::Problem pb = sw::testing::random_problem(seed, opt);
    if (pb.levels.size() < 3) continue;
    ++many;
    sw::LexLsSolver solver;
    sw::CascadeSolver reference;
    const sw::Result ref = reference.solve(pb);
    ASSERT_EQ(ref.info.status, sw::Status::Solved) << "seed " << seed;
    const sw::Result first = solver.solve(pb);
    ASSERT_EQ(first.info.status, sw::Status::Solved) << "seed " << seed;
    const double scale = sw::testing::problem_scale(pb);

    const sw::Result exact = solver.solve(pb, {&first.active_set, &first.x});
    ASSERT_EQ(exact.info.status, sw::Status::Solved) << "seed " << seed;
    expect_same_norms(ref, exact, scale, "exact, seed " + std::to_string(seed));
    EXPECT_LE(sw::testing::kkt_residual(pb, exact.x), 1e-6) << "exact, seed " << seed;
    certified += exact.info.active_set_changes == 0 && exact.info.iterations == 1;

    std::mt19937 rng(seed);
    const sw::ActiveSet near = sw::testing::flip_rows(pb, first.active_set, 2, rng);
    const sw::Result nearly = solver.solve(pb, {&near, &first.x});
    ASSERT_EQ(nearly.info.status, sw::Status::Solved) << "seed " << seed;
    expect_same_norms(ref, nearly, scale, "nearly exact, seed " + std::to_string(seed));
    EXPECT_LE(sw::testing::kkt_residual(pb, nearly.x), 1e-6) << "nearly exact, seed " << seed;

    sw::ActiveSet wrong = first.active_set;
    for (auto& level : wrong.rows)
      for (sw::Bound& b : level) b = static_cast<sw::Bound>(std::uniform_int_distribution<int>(0, 2)(rng));
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(pb.num_variables);
    const sw::Result wrong_start = solver.solve(pb, {&wrong, &zero});
    ASSERT_EQ(wrong_start.info.status, sw::Status::Solved) << "seed " << seed;
    expect_same_norms(ref, wrong_start, scale, "wrong, seed " + std::to_string(seed));
    EXPECT_LE(sw::testing::kkt_residual(pb, wrong_start.x), 1e-6) << "wrong, seed " << seed;
  }
  EXPECT_GE(many, 60);
  EXPECT_GE(certified * 10, many * 8) << certified << " of " << many << " exact guesses certified";
}

// The hierarchy of time (20 levels) of the walking MPC from each period's own
// answer: an optimum by the recomputed optimality conditions (the deep
// levels' norms are not compared: they move with the feasibility tolerance
// of the levels above them, as in WalkingMpcShiftedGuess), certified in one
// pass where the optimum is not degenerate (a share of the periods: see
// docs/solver.md, "Certification of a candidate active set").
TEST(solver_warm_start, HierarchyOfTimeFromItsOwnAnswer) {
  sw::testing::WalkingMpcOptions o;
  o.hierarchy_of_time = true;
  sw::testing::WalkingMpc mpc(o);
  sw::Problem pb;
  sw::LexLsSolver solver, checker;
  int periods = 0, certified = 0;
  for (int k = 0; k < 40; ++k) {
    mpc.build(pb);
    const sw::Result cold = solver.solve(pb);
    ASSERT_EQ(cold.info.status, sw::Status::Solved) << "period " << k;
    const sw::Result& exact = checker.solve(pb, {&cold.active_set, &cold.x});
    ASSERT_EQ(exact.info.status, sw::Status::Solved) << "period " << k;
    EXPECT_LE(sw::testing::kkt_residual(pb, exact.x), 1e-6) << "period " << k;
    EXPECT_LE(exact.info.kkt_residual, 1e-6) << "period " << k;
    EXPECT_NEAR(std::sqrt(exact.squared_norm[0]), std::sqrt(cold.squared_norm[0]), 1e-6) << "period " << k;
    ++periods;
    certified += exact.info.active_set_changes == 0;
    mpc.advance(cold.x);
  }
  EXPECT_GE(certified * 4, periods) << certified << " of " << periods << " periods certified";
}
