// Certification of degenerate many-level optima (the cone test of
// server/solver/src/cone_test.cpp): hierarchies built like the hierarchy of
// time, a first level of inequalities with many rows at a bound at its
// optimum (positive combinations of each other, scaled copies: more rows at
// a bound than the multipliers need), then levels whose rows demand more
// than the first level allows (each one violated, its gradient balanced by
// a cone of the first level's rows, not by a unique basis), then an
// objective. From the problem's own answer (exact) and from it with rows
// changed (nearly exact), the answer is CascadeSolver's on every level's
// violation norm and satisfies the optimality conditions recomputed from
// the data (a nonnegative least squares for the multipliers, independent of
// the solver); most exact guesses are certified in one pass, with no
// cascade iteration and no active-set change.
#include "safewalk/solver/lexls.hpp"
#include "support/degenerate_hierarchy.hpp"
#include "support/random_problems.hpp"
#include "support/same_optimum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace sw = safewalk::solver;

namespace {

constexpr unsigned kSeeds = 40;          // problems drawn
constexpr double kNormTolerance = 1e-9;  // per level, relative to the problem's scale
constexpr double kKktTolerance = 1e-6;   // the independent KKT check's residual
constexpr int kFlips = 2;                // rows changed in a nearly exact guess

void expect_same_optimum(const sw::Problem& pb, const sw::Result& ref, const sw::Result& r, const std::string& what) {
  sw::testing::expect_same_optimum(pb, ref, r, what, kNormTolerance, kKktTolerance);
  EXPECT_LE(r.info.kkt_residual, kKktTolerance) << what;
}

}  // namespace

TEST(solver_cone_test, DegenerateHierarchiesFromExactAndNearlyExactGuesses) {
  int problems = 0, certified = 0, degenerate = 0;
  std::mt19937 flip_rng(7);
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const sw::Problem pb = sw::testing::degenerate_hierarchy(seed);
    const std::string id = "seed " + std::to_string(seed) + " (n = " + std::to_string(pb.num_variables) + ")";
    sw::CascadeSolver reference;
    const sw::Result ref = reference.solve(pb);
    ASSERT_EQ(ref.info.status, sw::Status::Solved) << id;
    sw::LexLsSolver cold_solver, solver;
    const sw::Result cold = cold_solver.solve(pb);
    expect_same_optimum(pb, ref, cold, id + " cold");
    ++problems;
    // degenerate: more first-level rows at their bound than n
    int at_bound = 0;
    for (const sw::Bound b : cold.active_set.rows[0]) at_bound += b != sw::Bound::Inactive;
    const Eigen::VectorXd a0 = pb.levels[0].A * cold.x;
    int tight = 0;
    for (int i = 0; i < a0.size(); ++i) tight += std::abs(a0[i] - pb.levels[0].ub[i]) <= 1e-9 * (1.0 + std::abs(a0[i]));
    degenerate += tight > at_bound;
    const sw::Result exact = solver.solve(pb, {&cold.active_set, &cold.x});
    expect_same_optimum(pb, ref, exact, id + " exact");
    const int levels = static_cast<int>(pb.levels.size());
    if (exact.info.certified_levels == levels && exact.info.level_iterations == 0) {
      EXPECT_EQ(exact.info.active_set_changes, 0) << id;
      EXPECT_EQ(exact.info.iterations, 1) << id;
      ++certified;
    }
    const sw::ActiveSet near = sw::testing::flip_rows(pb, cold.active_set, kFlips, flip_rng);
    const sw::Result nearly = solver.solve(pb, {&near, &cold.x});
    expect_same_optimum(pb, ref, nearly, id + " nearly exact");
  }
  std::printf("degenerate hierarchies certified from their own answer: %d of %d (%d with more rows at the first "
              "level's bound than its final working set)\n",
              certified, problems, degenerate);
  EXPECT_GE(certified * 10, problems * 8) << certified << " of " << problems << " exact guesses certified";
  EXPECT_GE(degenerate * 2, problems) << "the problems are not degenerate";
}
