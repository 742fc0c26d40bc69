// The stopping continuation of a walk alone starts from a periodic guess
// (PeriodicGuess::FourStepsCertified: the stop two or four steps back,
// matched to 1e-2, certified by the solver), and its answer does not depend
// on the guess: it is the stop that a planner with no memory plans from the
// same state.
#include "closed_loop.hpp"
#include "plan_output.hpp"
#include "sqp_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

constexpr int kPeriods = 200;         // a 20 s walk at 0.5 m/s
constexpr int kSettled = 60;          // periods after which the walk repeats (docs/safe_sqp.md, "Cost")
constexpr double kWalkSpeed = 0.5;    // m/s
constexpr double kSameAnswer = 1e-9;  // m, m/s: two solves of one problem to the solver's accuracy

double largest_difference(const PlanSample& a, const PlanSample& b) {
  return std::max({(a.com - b.com).lpNorm<Eigen::Infinity>(), (a.com_velocity - b.com_velocity).lpNorm<Eigen::Infinity>(),
                   (a.cop - b.cop).lpNorm<Eigen::Infinity>()});
}

}  // namespace

// Table 8.9's boxes walking alone: the walk cycles over four steps (the left
// foot's yaw alternates), so its fixed-timing continuation repeats four
// steps back, not two. Safe SQP's own solves add nothing to the counters
// (they count fixed-timing solves): every count is the continuation's.
TEST(ContinuationPeriodic, SafeSqpWalkAloneTakesTheCertifiedGuess) {
  PlannerConfig cfg = table_8_9_config();
  cfg.sqp.warm_start = SqpWarmStart::TwoSteps;
  Planner planner(cfg);
  planner.set_goal(velocity_goal(kWalkSpeed));
  const auto loop = run_loop(planner, standing_state(), kPeriods);
  int settled = 0, with_continuation = 0, taken = 0, certified = 0;
  for (int k = kSettled; k < kPeriods; ++k) {
    const Plan& p = loop[static_cast<std::size_t>(k)].plan;
    ASSERT_EQ(p.status, PlanStatus::Walking) << "period " << k << ": " << p.message;
    ++settled;
    with_continuation += !p.stop_samples.empty();
    EXPECT_LE(p.stats.periodic_guesses, 1u) << "period " << k << ": one continuation solve walking alone";
    EXPECT_LE(p.stats.periodic_certified, p.stats.periodic_guesses) << "period " << k;
    taken += static_cast<int>(p.stats.periodic_guesses);
    certified += static_cast<int>(p.stats.periodic_certified);
  }
  EXPECT_EQ(with_continuation, settled) << "a walk at 0.5 m/s does not end at rest: every plan has a continuation";
  EXPECT_GE(taken, settled * 9 / 10) << "the continuation's periodic guess taken in " << taken << " of " << settled
                                    << " settled periods";
  EXPECT_EQ(certified, taken) << "a periodic guess of a settled walk is its answer";
  RecordProperty("periodic_taken", std::to_string(taken) + " of " + std::to_string(settled));
}

// Fixed timing walking alone: each continuation equals the stop of a fresh
// planner (no memory: a cold solve) from the plan's samples[1] with no goal
// (the emergency-stop strategy: Hierarchy 1, rest at N, no reference), and
// the continuation's solve starts from its periodic guess once the walk
// repeats. Its counts are those of the period less those of the same
// planner without continuations, whose plans are the same
// (test_planner_no_continuation).
TEST(ContinuationPeriodic, FixedTimingContinuationIsTheColdStop) {
  const PlannerConfig cfg = default_config();
  ASSERT_EQ(cfg.strategy, Strategy::Mitigation) << "the walk alone plans with the plain hierarchy";
  PlannerConfig without_cfg = cfg;
  without_cfg.stopping_continuation = false;
  Planner planner(cfg), without(without_cfg);
  planner.set_goal(velocity_goal(kWalkSpeed));
  without.set_goal(velocity_goal(kWalkSpeed));
  const auto loop = run_loop(planner, standing_state(), kPeriods);
  const auto strategy_only = run_loop(without, standing_state(), kPeriods);
  PlannerConfig cold_cfg = cfg;
  cold_cfg.strategy = Strategy::EmergencyStop;
  int compared = 0, taken = 0, certified = 0, settled = 0;
  double worst = 0.0;
  for (int k = 0; k < kPeriods; ++k) {
    const Plan& p = loop[static_cast<std::size_t>(k)].plan;
    if (k >= kSettled) {
      const SolveStats& alone = strategy_only[static_cast<std::size_t>(k)].plan.stats;
      ASSERT_GE(p.stats.periodic_guesses, alone.periodic_guesses) << "period " << k;
      ASSERT_GE(p.stats.periodic_certified, alone.periodic_certified) << "period " << k;
      ++settled;
      taken += static_cast<int>(p.stats.periodic_guesses - alone.periodic_guesses);
      certified += static_cast<int>(p.stats.periodic_certified - alone.periodic_certified);
    }
    if (p.stop_samples.empty()) continue;
    Planner cold(cold_cfg);
    const Plan& c = cold.plan(state_at_sample(p, 1));
    ASSERT_FALSE(c.samples.empty()) << "period " << k << ": " << c.message;
    ASSERT_EQ(c.samples.size(), p.stop_samples.size()) << "period " << k;
    for (std::size_t i = 0; i < c.samples.size(); ++i) {
      const double d = largest_difference(c.samples[i], p.stop_samples[i]);
      worst = std::max(worst, d);
      EXPECT_LE(d, kSameAnswer) << "period " << k << " sample " << i;
    }
    ASSERT_EQ(c.footsteps.size(), p.stop_footsteps.size()) << "period " << k;
    for (std::size_t j = 0; j < c.footsteps.size(); ++j)
      EXPECT_LE((c.footsteps[j].position - p.stop_footsteps[j].position).lpNorm<Eigen::Infinity>(), kSameAnswer)
          << "period " << k << " footstep " << j;
    ++compared;
  }
  EXPECT_GE(compared, kPeriods - kSettled) << "continuations compared";
  EXPECT_GE(taken, settled * 9 / 10) << "the continuation's periodic guess taken in " << taken << " of " << settled
                                    << " settled periods";
  EXPECT_EQ(certified, taken) << "a periodic guess of a settled walk is its answer";
  char text[32];
  std::snprintf(text, sizeof text, "%.3g m", worst);
  RecordProperty("largest_difference", text);
  RecordProperty("periodic_taken", std::to_string(taken) + " of " + std::to_string(settled));
}

// The emergency-stop strategy walking alone gives a continuation in some
// periods only (its other plans end at rest): its solves are not of
// consecutive periods, and each continuation is still the cold stop.
TEST(ContinuationPeriodic, EmergencyStopWalkContinuationsAreTheColdStop) {
  const PlannerConfig cfg = config_for(Strategy::EmergencyStop);
  Planner planner(cfg);
  planner.set_goal(velocity_goal(kWalkSpeed));
  const auto loop = run_loop(planner, standing_state(), kPeriods);
  int compared = 0;
  for (int k = 0; k < kPeriods; ++k) {
    const Plan& p = loop[static_cast<std::size_t>(k)].plan;
    if (p.stop_samples.empty()) continue;
    Planner cold(cfg);
    const Plan& c = cold.plan(state_at_sample(p, 1));
    ASSERT_EQ(c.samples.size(), p.stop_samples.size()) << "period " << k << ": " << c.message;
    for (std::size_t i = 0; i < c.samples.size(); ++i)
      EXPECT_LE(largest_difference(c.samples[i], p.stop_samples[i]), kSameAnswer) << "period " << k << " sample " << i;
    ++compared;
  }
  EXPECT_GT(compared, 0) << "no continuation to compare";
  EXPECT_LT(compared, kPeriods) << "every plan had a continuation: the periods are consecutive";
  RecordProperty("compared", std::to_string(compared));
}
