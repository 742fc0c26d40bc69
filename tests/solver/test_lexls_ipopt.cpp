// Ipopt as an independent solver: single-level problems and the cascade
// solved level by level with Ipopt agree with LexLsSolver on the objective
// values ||v_k||^2 to 1e-6 relative.
#include "safewalk/solver/lexls.hpp"
#include "support/ipopt_cascade.hpp"
#include "support/random_problems.hpp"
#include "support/walking_mpc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace sw = safewalk::solver;
using sw::testing::random_problem;
using sw::testing::solve_with_ipopt;

namespace {

constexpr double kRelative = 1e-6;
// Below the first level, Ipopt's cascade fixes each level's minimizers from
// its own interior-point solution (accurate to ~1e-8), and that error is
// amplified by the later levels: the comparison there is looser.
constexpr double kRelativeLowerLevels = 1e-4;

// Returns false when Ipopt itself did not converge (then nothing is compared).
bool expect_same_objectives(const sw::Problem& pb, const char* what, unsigned seed) {
  sw::LexLsSolver solver;
  const sw::Result& r = solver.solve(pb);
  EXPECT_EQ(r.info.status, sw::Status::Solved) << what << " seed " << seed;
  const auto ip = solve_with_ipopt(pb);
  if (!ip.ok) return false;
  EXPECT_EQ(ip.objective.size(), pb.levels.size());
  for (std::size_t k = 0; k < pb.levels.size(); ++k) {
    const double a = r.squared_norm[k], b = ip.objective[k];
    const double rel = k == 0 ? kRelative : kRelativeLowerLevels;
    EXPECT_LE(std::abs(a - b), rel * std::max({1.0, std::abs(a), std::abs(b)}))
        << what << " seed " << seed << " level " << k << ": lexls " << a << " ipopt " << b;
  }
  return true;
}

}  // namespace

TEST(solver_ipopt, SingleLevelProblems) {
  sw::testing::RandomProblemOptions opt;
  opt.max_levels = 1;
  opt.min_variables = 1;
  opt.max_variables = 30;
  int compared = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) compared += expect_same_objectives(random_problem(seed, opt), "single", seed);
  EXPECT_GE(compared, 36);  // Ipopt converged on (almost) all
}

TEST(solver_ipopt, CascadeLevelByLevel) {
  sw::testing::RandomProblemOptions opt;
  opt.max_levels = 4;
  opt.min_variables = 1;
  opt.max_variables = 20;
  // Ipopt may fail on the degenerate (duplicated / rank-deficient) equality
  // sets that fixing the earlier levels creates; those cases are skipped.
  int compared = 0;
  for (unsigned seed = 101; seed <= 130; ++seed) compared += expect_same_objectives(random_problem(seed, opt), "cascade", seed);
  EXPECT_GE(compared, 24);
}

TEST(solver_ipopt, WalkingMpcProblems) {
  for (bool hot : {false, true}) {
    sw::testing::WalkingMpcOptions o;
    o.hierarchy_of_time = hot;
    sw::testing::WalkingMpc mpc(o);
    sw::Problem pb;
    sw::LexLsSolver solver;
    for (int k = 0; k < 24; ++k) {
      mpc.build(pb);
      const sw::Result& r = solver.solve(pb);
      if (k % 6 == 5) {
        EXPECT_TRUE(expect_same_objectives(pb, hot ? "mpc hierarchy" : "mpc", k));
      }
      mpc.advance(r.x);
    }
  }
}
