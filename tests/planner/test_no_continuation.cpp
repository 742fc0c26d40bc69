// PlannerConfig::stopping_continuation = false (safewalk-eval
// --no-continuation): the plans are those of the planner with its
// continuations, sample for sample, only without their stopping
// continuation and its solves. The continuations have solvers of their own
// and are solved after the period's plan is final, so nothing of the plan
// may depend on them.
#include "closed_loop.hpp"
#include "crowd_walk.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

constexpr int kPeriods = 150;           // 15 s of walking into the crowd
constexpr int kCrowdSize = 16;          // section 8.2's crowds
constexpr std::uint64_t kCrowdSeed = 2;

void expect_same_plan(const Plan& a, const Plan& b, int k) {
  EXPECT_EQ(a.status, b.status) << "period " << k;
  EXPECT_EQ(a.collision_delay, b.collision_delay) << "period " << k;
  ASSERT_EQ(a.samples.size(), b.samples.size()) << "period " << k;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].com, b.samples[i].com) << "period " << k << " sample " << i;
    EXPECT_EQ(a.samples[i].com_velocity, b.samples[i].com_velocity) << "period " << k << " sample " << i;
    EXPECT_EQ(a.samples[i].com_acceleration, b.samples[i].com_acceleration) << "period " << k << " sample " << i;
    EXPECT_EQ(a.samples[i].cop, b.samples[i].cop) << "period " << k << " sample " << i;
  }
  ASSERT_EQ(a.footsteps.size(), b.footsteps.size()) << "period " << k;
  for (std::size_t j = 0; j < a.footsteps.size(); ++j)
    EXPECT_EQ(a.footsteps[j].position, b.footsteps[j].position) << "period " << k << " footstep " << j;
}

}  // namespace

TEST(NoContinuation, SamePlansWithoutTheirContinuationsAndTheirSolves) {
  for (const Strategy strategy : {Strategy::Mitigation, Strategy::EmergencyStop, Strategy::DeferrableStop,
                                  Strategy::MitigationRelaxed}) {
    SCOPED_TRACE(to_string(strategy));
    PlannerConfig with_cfg = config_for(strategy);
    PlannerConfig without_cfg = with_cfg;
    without_cfg.stopping_continuation = false;
    Planner with(with_cfg), without(without_cfg);
    const auto a = walk_into_crowd(with, kCrowdSize, kCrowdSeed, kPeriods);
    const auto b = walk_into_crowd(without, kCrowdSize, kCrowdSeed, kPeriods);
    ASSERT_EQ(a.size(), b.size());
    int continuations = 0, fewer_solves = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const int period = static_cast<int>(k);
      expect_same_plan(a[k].plan, b[k].plan, period);
      EXPECT_TRUE(b[k].plan.stop_samples.empty()) << "period " << period;
      EXPECT_TRUE(b[k].plan.stop_footsteps.empty()) << "period " << period;
      // The continuation's solves are the difference of the counts.
      EXPECT_LE(b[k].plan.stats.solves, a[k].plan.stats.solves) << "period " << period;
      EXPECT_LE(b[k].plan.stats.iterations, a[k].plan.stats.iterations) << "period " << period;
      if (!a[k].plan.stop_samples.empty()) ++continuations;
      if (b[k].plan.stats.solves < a[k].plan.stats.solves) ++fewer_solves;
    }
    // The walk has plans that need a continuation, and none of them got one
    // or solved for one without the flag.
    EXPECT_GT(continuations, 0);
    EXPECT_GE(fewer_solves, continuations);
  }
}
