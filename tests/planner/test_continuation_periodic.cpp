// The stopping continuation of a walk alone starts from a periodic guess
// (PeriodicGuess::FourStepsCertified: the stop two or four steps back,
// matched to 1e-2, certified by the solver), and its answer does not depend
// on the guess: it is the stop that a planner with no memory plans from the
// same state.
#include "closed_loop.hpp"
#include "crowd_walk.hpp"
#include "plan_output.hpp"
#include "sqp_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

namespace {

// Samples of `tau` from `t` to the end of `foot` (a whole number with
// variable timing: every foot lasts whole samples of the plan it is on).
double samples_left(const Footstep& foot, double t, double tau) { return (foot.start_time + foot.duration - t) / tau; }

// Table 8.9's boxes, Safe SQP: every continuation (a fixed-timing stop, at
// mpc.tau) keeps its first foot for as many samples as the period's plan
// (at its own tau*) has left on it after samples[1], where the continuation
// branches. Counting them in the last plan's tau instead gives another count
// whenever tau* moved between two periods. A continuation that settles on
// its foot (a robot slower than goal.settle_speed at samples[1]) keeps the
// foot beyond its horizon instead and is not compared. Returns the plans
// compared and, through `moved`, those whose tau differs from the last plan's.
int check_continuation_foot(const std::vector<LoopRecord>& loop, const PlannerConfig& cfg, int& moved) {
  constexpr double kWhole = 1e-6;  // samples: a whole count
  int compared = 0;
  moved = 0;
  for (std::size_t k = 1; k < loop.size(); ++k) {
    const Plan& p = loop[k].plan;
    if (p.stop_samples.empty() || p.samples.size() < 2) continue;
    const RobotState s1 = state_at_sample(p, 1);
    if (s1.com_velocity.norm() < cfg.goal.settle_speed) continue;
    const double plan_left = samples_left(s1.support, s1.stamp, p.tau);
    const double stop_left = samples_left(p.stop_footsteps.front(), p.stop_samples.front().time, cfg.mpc.tau);
    EXPECT_NEAR(plan_left, std::round(plan_left), kWhole) << "period " << k << ": the plan's foot, tau " << p.tau;
    EXPECT_NEAR(stop_left, plan_left, kWhole)
        << "period " << k << ": the continuation's first foot (tau " << cfg.mpc.tau << ") against the plan's (tau "
        << p.tau << ", the last plan's " << loop[k - 1].plan.tau << ")";
    moved += std::abs(p.tau - loop[k - 1].plan.tau) > 1e-12;
    ++compared;
  }
  return compared;
}

}  // namespace

TEST(ContinuationTiming, SafeSqpContinuationKeepsThePlansSampleCountOnTheFoot) {
  const PlannerConfig cfg = table_8_9_config();
  {
    Planner planner(cfg);
    planner.set_goal(velocity_goal(kWalkSpeed));
    int moved = 0;
    const int compared = check_continuation_foot(run_loop(planner, standing_state(), kPeriods), cfg, moved);
    EXPECT_GE(compared, kPeriods / 2) << "walking alone";
    EXPECT_GE(moved, compared / 2) << "tau seldom moved between two periods: the test shows little";
    RecordProperty("alone", std::to_string(compared) + " compared, tau moved in " + std::to_string(moved));
  }
  {
    Planner planner(cfg);
    int moved = 0;
    const int compared = check_continuation_foot(walk_into_crowd(planner, 10, 3, 120), cfg, moved);
    EXPECT_GT(compared, 0) << "among people";
    RecordProperty("crowd", std::to_string(compared) + " compared, tau moved in " + std::to_string(moved));
  }
}
