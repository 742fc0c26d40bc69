// Certified answers are optimal level by level (support/optimal_levels.hpp:
// each level's objective against cold cascades') on the walking MPC in
// closed loop, the benchmark's families (one constraint level, the
// hierarchy of time, nobody near), from the shifted guess and from the
// problem's own answer.
#include "safewalk/solver/lexls.hpp"
#include "support/optimal_levels.hpp"
#include "support/random_problems.hpp"
#include "support/walking_mpc.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

namespace sw = safewalk::solver;
using sw::testing::Comparison;
using sw::testing::Tally;
using sw::testing::compare;
using sw::testing::level_objectives;
using sw::testing::reference;

namespace {

constexpr int kPeriods = 60;  // closed-loop periods (as the benchmark)
constexpr int kSkip = 5;      // start-up transient not compared

// The benchmark's closed loop (its 20 levels recorded by the cascade alone).
std::vector<sw::testing::ClosedLoopPeriod> closed_loop(bool hierarchy_of_time, int people) {
  sw::testing::WalkingMpcOptions o;
  o.hierarchy_of_time = hierarchy_of_time;
  o.people = people;
  sw::Settings settings;
  if (hierarchy_of_time) settings.identification_weight = 0.0;
  return sw::testing::closed_loop(o, settings, kPeriods, kSkip);
}

void check_family(const char* name, bool hierarchy_of_time, int people) {
  const std::vector<sw::testing::ClosedLoopPeriod> periods = closed_loop(hierarchy_of_time, people);
  Tally shifted, exact;
  sw::LexLsSolver solver;
  for (std::size_t i = 0; i < periods.size(); ++i) {
    const sw::testing::ClosedLoopPeriod& p = periods[i];
    const double scale = sw::testing::problem_scale(p.problem);
    const std::vector<double> f_ref = reference(p.problem, scale);
    ASSERT_FALSE(f_ref.empty()) << name << " period " << i << ": no reference solved";
    const sw::Result& rs = solver.solve(p.problem, {&p.as_guess, &p.x_guess});
    const Comparison cs = compare(level_objectives(p.problem, rs.x), f_ref, scale);
    EXPECT_FALSE(cs.above) << name << " period " << i << " shifted: level " << cs.level << " above the optimum by "
                           << cs.excess << " (relative), certified " << rs.info.certified_levels << " levels, "
                           << rs.info.level_iterations << " level iterations";
    shifted.add(cs);
    const sw::Result& re = solver.solve(p.problem, {&p.as_final, &p.x_final});
    const Comparison ce = compare(level_objectives(p.problem, re.x), f_ref, scale);
    EXPECT_FALSE(ce.above) << name << " period " << i << " exact: level " << ce.level << " above the optimum by "
                           << ce.excess << " (relative), certified " << re.info.certified_levels << " levels, "
                           << re.info.level_iterations << " level iterations";
    exact.add(ce);
  }
  std::printf("%s: shifted %d answers, %d above the cascade (worst %.3g), %d below; exact %d, %d above (worst %.3g), "
              "%d below\n",
              name, shifted.answers, shifted.above, shifted.worst, shifted.below, exact.answers, exact.above, exact.worst,
              exact.below);
}

}  // namespace

TEST(solver_optimal_levels, WalkingMpcOneLevelShiftedAndExactGuesses) { check_family("one_level", false, 4); }

TEST(solver_optimal_levels, WalkingMpcHierarchyOfTimeShiftedAndExactGuesses) {
  check_family("hierarchy20", true, 4);
}

TEST(solver_optimal_levels, WalkingMpcNobodyNearShiftedAndExactGuesses) { check_family("walking", false, 0); }

