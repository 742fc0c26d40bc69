// Ipopt as an independent solver: on single-level problems and on the
// cascade solved level by level with Ipopt, the objective values ||v_k||^2
// agree with LexLsSolver's to 1e-6 relative, on every level. The cascade is
// checked two ways: Ipopt's own cascade (each level's minimizers fixed from
// Ipopt's solution: fully independent), and anchored (each level solved by
// Ipopt over the earlier levels' minimizer sets taken at LexLsSolver's
// optimum, so each level's optimal value is verified on its own). Ipopt runs
// with exact bounds (bound_relax_factor 0, constr_viol_tol 1e-10) and
// without the dependent fixed equalities (support/ipopt_cascade.cpp).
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

// Returns false when Ipopt itself did not converge (then nothing is compared).
bool expect_same_objectives(const sw::Problem& pb, const char* what, unsigned seed, bool anchored = false,
                            double relative = kRelative) {
  sw::LexLsSolver solver;
  const sw::Result& r = solver.solve(pb);
  EXPECT_EQ(r.info.status, sw::Status::Solved) << what << " seed " << seed;
  const auto ip = solve_with_ipopt(pb, 1e-12, 1e-7, anchored ? &r.x : nullptr);
  if (!ip.ok) return false;
  EXPECT_EQ(ip.objective.size(), pb.levels.size());
  for (std::size_t k = 0; k < pb.levels.size(); ++k) {
    const double a = r.squared_norm[k], b = ip.objective[k];
    EXPECT_LE(std::abs(a - b), relative * std::max({1.0, std::abs(a), std::abs(b)}))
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
  EXPECT_GE(compared, 40);
}

TEST(solver_ipopt, CascadeLevelByLevel) {
  sw::testing::RandomProblemOptions opt;
  opt.max_levels = 4;
  opt.min_variables = 1;
  opt.max_variables = 20;
  // A problem on which Ipopt itself reports a failure is not compared; with
  // the dependent fixed equalities left out, that is 1 of these 30.
  int compared = 0;
  for (unsigned seed = 101; seed <= 130; ++seed) compared += expect_same_objectives(random_problem(seed, opt), "cascade", seed);
  EXPECT_GE(compared, 29);
}

TEST(solver_ipopt, CascadeAnchoredEveryLevelTo1e6) {
  sw::testing::RandomProblemOptions opt;
  opt.max_levels = 4;
  opt.min_variables = 1;
  opt.max_variables = 20;
  int compared = 0;
  for (unsigned seed = 101; seed <= 130; ++seed)
    compared += expect_same_objectives(random_problem(seed, opt), "anchored cascade", seed, true);
  EXPECT_GE(compared, 29);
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
        // Ipopt's own cascade over 20 levels: a row whose violation is near the
        // fixing threshold (1e-7) can be fixed by Ipopt's iterate and not by
        // ours, and the last level is sensitive to it (seen: 2e-6). The
        // anchored check below holds every level to 1e-6.
        EXPECT_TRUE(expect_same_objectives(pb, hot ? "mpc hierarchy" : "mpc", k, false, hot ? 1e-5 : kRelative));
        EXPECT_TRUE(expect_same_objectives(pb, hot ? "mpc hierarchy (anchored)" : "mpc (anchored)", k, true));
      }
      mpc.advance(r.x);
    }
  }
}
