// Certified answers are optimal level by level (support/optimal_levels.hpp:
// each level's objective against cold cascades'): random degenerate
// hierarchies whose collision-like levels ask for little (demands of 1e-7 ..
// 1e-5 beyond what the first level allows: gradients far below 1, where an
// acceptance with an absolute floor passes nearly any multipliers), from
// their own answer and from it with rows changed (nearly exact).
#include "safewalk/solver/lexls.hpp"
#include "support/degenerate_hierarchy.hpp"
#include "support/optimal_levels.hpp"
#include "support/random_problems.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace sw = safewalk::solver;
using sw::testing::Comparison;
using sw::testing::Tally;
using sw::testing::compare;
using sw::testing::level_objectives;
using sw::testing::reference;

namespace {

constexpr unsigned kSeeds = 200;     // degenerate hierarchies drawn
constexpr double kMinDemand = 1e-7;  // their demands beyond what the first level allows
constexpr double kMaxDemand = 1e-5;
constexpr int kFlips = 4;            // rows changed in a nearly exact guess

}  // namespace
TEST(solver_optimal_levels, DegenerateHierarchiesOfSmallDemandsFromExactAndNearlyExactGuesses) {
  sw::testing::DegenerateHierarchyOptions o;
  o.min_demand = kMinDemand;
  o.max_demand = kMaxDemand;
  std::mt19937 flip_rng(11);
  Tally exact, nearly;
  int certified = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const sw::Problem pb = sw::testing::degenerate_hierarchy(seed, o);
    const std::string id = "seed " + std::to_string(seed);
    const double scale = sw::testing::problem_scale(pb);
    const std::vector<double> f_ref = reference(pb, scale);
    ASSERT_FALSE(f_ref.empty()) << id << ": no reference solved";
    sw::LexLsSolver cold_solver, solver;
    const sw::Result cold = cold_solver.solve(pb);
    const sw::Result& re = solver.solve(pb, {&cold.active_set, &cold.x});
    const Comparison ce = compare(level_objectives(pb, re.x), f_ref, scale);
    EXPECT_FALSE(ce.above) << id << " exact: level " << ce.level << " above the optimum by " << ce.excess;
    exact.add(ce);
    certified += re.info.certified_levels == static_cast<int>(pb.levels.size()) && re.info.level_iterations == 0;
    const sw::ActiveSet near = sw::testing::flip_rows(pb, cold.active_set, kFlips, flip_rng);
    const sw::Result& rn = solver.solve(pb, {&near, &cold.x});
    const Comparison cn = compare(level_objectives(pb, rn.x), f_ref, scale);
    EXPECT_FALSE(cn.above) << id << " nearly exact: level " << cn.level << " above the optimum by " << cn.excess;
    nearly.add(cn);
  }
  std::printf("small demands: exact %d answers (%d certified), %d above the cascade (worst %.3g), %d below; nearly "
              "exact %d, %d above (worst %.3g), %d below\n",
              exact.answers, certified, exact.above, exact.worst, exact.below, nearly.answers, nearly.above,
              nearly.worst, nearly.below);
}
