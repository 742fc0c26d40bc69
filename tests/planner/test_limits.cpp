// The solver's work limits in the planner (solver.max_iterations,
// max_active_set_changes, time_limit): a solve stopped at a limit is no
// plan. The planner answers PLAN_SOLVER_FAILURE, follows the rest of the last
// safe plan (or stands still at rest), says which limit stopped the solve,
// and plans again as soon as a solve converges.
#include "closed_loop.hpp"
#include "crowd_walk.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

constexpr int kPeriods = 120;          // 12 s of walking into the crowd
constexpr int kCrowdSize = 16;         // section 8.2's crowds
constexpr std::uint64_t kCrowdSeed = 3;
// The limits of the walks, as quantiles of the unlimited walk's single-solve
// iterations: a walk that follows the last safe plan has a staler warm
// start, and below the 0.85 quantile the mitigation walk never converges
// again (0.85 - 0.95 all pass); half the deferrable stop's solves stopped
// still leave shorter horizons to plan with.
constexpr double kOccasionalLimit = 0.9;
constexpr double kMedianLimit = 0.5;

bool verified(PlanStatus s) {
  return s == PlanStatus::Walking || s == PlanStatus::Stopping || s == PlanStatus::GoalReached ||
         s == PlanStatus::CollisionMitigation || s == PlanStatus::NoGoal;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The strategy's configuration without a period budget.
PlannerConfig unbudgeted(Strategy strategy) {
  PlannerConfig cfg = config_for(strategy);
  cfg.period_budget = PeriodBudget{0, 0};
  return cfg;
}

// Walks kPeriods periods against the crowd; every plan with its state.
std::vector<LoopRecord> walk_into_crowd(Planner& planner) {
  return test::walk_into_crowd(planner, kCrowdSize, kCrowdSeed, kPeriods);
}

// The largest single solve's iterations of the periods, sorted.
std::vector<std::uint32_t> solve_iterations(const std::vector<LoopRecord>& run) {
  std::vector<std::uint32_t> v;
  for (const LoopRecord& r : run)
    if (r.plan.stats.solves > 0) v.push_back(r.plan.stats.iterations_max);
  std::sort(v.begin(), v.end());
  return v;
}

// `p` is `earlier` from p's stamp on: the same samples (copies), shifted.
::testing::AssertionResult follows(const Plan& p, const Plan& earlier) {
  const long k = std::lround((p.stamp - earlier.samples.front().time) / p.tau);
  if (k < 1 || k >= static_cast<long>(earlier.samples.size()))
    return ::testing::AssertionFailure() << "shift " << k << " outside the earlier plan";
  if (p.samples.size() != earlier.samples.size() - static_cast<std::size_t>(k))
    return ::testing::AssertionFailure() << p.samples.size() << " samples, the earlier plan has "
                                         << earlier.samples.size() - static_cast<std::size_t>(k) << " left";
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    const PlanSample& a = p.samples[i];
    const PlanSample& b = earlier.samples[i + static_cast<std::size_t>(k)];
    if (a.time != b.time || a.com != b.com || a.com_velocity != b.com_velocity || a.jerk != b.jerk)
      return ::testing::AssertionFailure() << "sample " << i << " differs from the earlier plan's " << i + k;
  }
  return ::testing::AssertionSuccess();
}

// What a walk with a limit gave.
struct LimitedWalk {
  int failures = 0;                ///< PLAN_SOLVER_FAILURE plans
  int followed = 0;                ///< ... that follow the last safe plan
  int verified_after_failure = 0;  ///< verified plans after the first failure
  int shortened_past_limit = 0;    ///< deferrable stop: shorter horizons after a limited one
};

// A walk with solver.max_iterations at the `quantile` of the single-solve
// iterations of the same walk without limit; every plan checked: a verified
// plan is never a limited solve's, a failure follows the last safe plan.
LimitedWalk limited_walk(Strategy strategy, double quantile) {
  LimitedWalk w;
  // The per-solve limits alone (the period's budget is tested below).
  Planner unlimited(unbudgeted(strategy));
  const std::vector<std::uint32_t> iterations = solve_iterations(walk_into_crowd(unlimited));
  EXPECT_FALSE(iterations.empty());
  if (iterations.empty()) return w;
  PlannerConfig cfg = unbudgeted(strategy);
  const auto at = static_cast<std::size_t>(quantile * static_cast<double>(iterations.size() - 1));
  cfg.solver.max_iterations = std::max(1, static_cast<int>(iterations[at]));
  const std::string limit = "solver stopped at solver.max_iterations = " + std::to_string(cfg.solver.max_iterations);

  Planner planner(cfg);
  const std::vector<LoopRecord> run = walk_into_crowd(planner);
  const Plan* last_safe = nullptr;  // the last plan the planner can follow
  for (std::size_t k = 0; k < run.size(); ++k) {
    const Plan& p = run[k].plan;
    const std::string where = "period " + std::to_string(k) + ": " + to_string(p.status) + " " + p.message;
    if (verified(p.status)) {
      // A plan of a converged solve; past a limited horizon only a shorter one.
      // (Its stopping continuation, a solve of its own, may stop at the
      // limit: then the plan goes without one and says so.)
      EXPECT_FALSE(contains(p.message, "solver failure")) << where;
      const std::string plan_part = p.message.substr(0, p.message.find("no stopping continuation: "));
      if (contains(plan_part, limit)) {
        EXPECT_TRUE(contains(p.message, "horizon shortened to")) << where;
        ++w.shortened_past_limit;
      }
      if (w.failures > 0) ++w.verified_after_failure;
      last_safe = &p;
    } else if (p.status == PlanStatus::EmergencyStop) {
      // Every horizon converged and none is safe: passive safety. Only the
      // alarm's diagnosis may have stopped at the limit, and dates nothing.
      EXPECT_FALSE(contains(p.message, "horizon ")) << where;
      if (contains(p.message, limit)) {
        EXPECT_TRUE(contains(p.message, "collision diagnosis: " + limit)) << where;
        EXPECT_EQ(p.collision_delay, -1) << where;
      }
      if (!(last_safe && follows(p, *last_safe))) last_safe = &p;  // a hold or a new stop
    } else {
      EXPECT_EQ(p.status, PlanStatus::SolverFailure) << where;
      EXPECT_TRUE(contains(p.message, limit)) << where;
      ++w.failures;
      if (contains(p.message, "following the last safe plan")) {
        EXPECT_TRUE(last_safe && follows(p, *last_safe)) << where;
        ++w.followed;
      } else if (contains(p.message, "a new stopping plan")) {
        last_safe = &p;
      } else {
        EXPECT_TRUE(contains(p.message, "standing still") || contains(p.message, "no previous plan")) << where;
      }
    }
  }
  return w;
}

// The first plans into the crowd with a limit every solve reaches: no safe
// plan yet, so the robot at rest stands still; the message names the limit.
Plan first_limited_plan(PlannerConfig cfg) {
  Planner planner(cfg);
  planner.set_goal(velocity_goal(0.5));
  CrowdObservation o;
  o.people = oncoming_crowd(kCrowdSize, kCrowdSeed);
  EXPECT_EQ(planner.set_crowd(o), "");
  return planner.plan(standing_state());
}

}  // namespace

TEST(PlannerLimits, IterationLimitFollowsTheLastSafePlanUnderMitigation) {
  const LimitedWalk w = limited_walk(Strategy::Mitigation, kOccasionalLimit);
  EXPECT_GT(w.failures, 0);
  EXPECT_GT(w.followed, 0);
  EXPECT_GT(w.verified_after_failure, 0) << "the planner plans again once a solve converges";
}

TEST(PlannerLimits, IterationLimitUnderTheEmergencyStop) {
  const LimitedWalk w = limited_walk(Strategy::EmergencyStop, kOccasionalLimit);
  EXPECT_GT(w.failures, 0);
  EXPECT_GT(w.followed, 0);
  EXPECT_GT(w.verified_after_failure, 0);
}

// The deferrable stop: a horizon whose solve stops at the limit is not a
// safe plan, a shorter one may be.
TEST(PlannerLimits, IterationLimitShortensTheDeferrableStop) {
  const LimitedWalk w = limited_walk(Strategy::DeferrableStop, kMedianLimit);
  EXPECT_GT(w.shortened_past_limit, 0);
}

TEST(PlannerLimits, EachLimitIsNamedWithItsValue) {
  PlannerConfig cfg = config_for(Strategy::Mitigation);
  cfg.solver.max_iterations = 1;
  Plan p = first_limited_plan(cfg);
  EXPECT_EQ(p.status, PlanStatus::SolverFailure) << p.message;
  EXPECT_TRUE(contains(p.message, "solver stopped at solver.max_iterations = 1 (1 iterations")) << p.message;
  EXPECT_TRUE(contains(p.message, "standing still")) << p.message;
  ASSERT_FALSE(p.samples.empty());
  for (const PlanSample& q : p.samples) EXPECT_EQ(q.jerk, Vec2::Zero());  // the hold plan, not the iterate

  cfg = config_for(Strategy::Mitigation);
  cfg.solver.max_active_set_changes = 1;
  p = first_limited_plan(cfg);
  EXPECT_EQ(p.status, PlanStatus::SolverFailure) << p.message;
  EXPECT_TRUE(contains(p.message, "solver stopped at solver.max_active_set_changes = 1 (")) << p.message;

  cfg = config_for(Strategy::DeferrableStop);
  cfg.solver.time_limit = 1e-9;
  p = first_limited_plan(cfg);
  EXPECT_EQ(p.status, PlanStatus::SolverFailure) << p.message;
  const int N = cfg.mpc.horizon_samples, n_min = cfg.mpc.min_horizon_samples;
  EXPECT_TRUE(contains(p.message, "horizon " + std::to_string(N) + ": solver stopped at solver.time_limit = 1e-09 s"))
      << p.message;
  // Its collision diagnosis stops too: no alarm from an unfinished solve.
  EXPECT_TRUE(contains(p.message, "collision diagnosis: solver stopped at solver.time_limit")) << p.message;
  EXPECT_EQ(p.collision_delay, -1);
  EXPECT_EQ(p.stats.solves, static_cast<std::uint32_t>(N - n_min + 2));  // N .. N_min, then the diagnosis
}

// With the shipped limits no period of a crowd walk reaches them.
TEST(PlannerLimits, ShippedLimitsAreNotReachedInACrowd) {
  for (const Strategy strategy : {Strategy::DeferrableStop, Strategy::Mitigation}) {
    Planner planner(config_for(strategy));
    const PlannerConfig& cfg = planner.config();
    for (const LoopRecord& r : walk_into_crowd(planner)) {
      EXPECT_NE(r.plan.status, PlanStatus::SolverFailure) << r.plan.message;
      EXPECT_LT(r.plan.stats.iterations_max, static_cast<std::uint32_t>(cfg.solver.max_iterations));
      EXPECT_LT(r.plan.stats.active_set_changes_max, static_cast<std::uint32_t>(cfg.solver.max_active_set_changes));
    }
  }
}

namespace {

// The period sums (iterations, active-set changes) of a walk's plans, sorted.
std::vector<std::uint32_t> period_sums(const std::vector<LoopRecord>& run, bool changes) {
  std::vector<std::uint32_t> v;
  for (const LoopRecord& r : run) v.push_back(changes ? r.plan.stats.active_set_changes : r.plan.stats.iterations);
  std::sort(v.begin(), v.end());
  return v;
}

bool same_samples(const Plan& a, const Plan& b) {
  if (a.samples.size() != b.samples.size()) return false;
  for (std::size_t i = 0; i < a.samples.size(); ++i)
    if (a.samples[i].com != b.samples[i].com || a.samples[i].jerk != b.samples[i].jerk) return false;
  return true;
}

}  // namespace

// solver.period_max_iterations / period_max_active_set_changes bound the
// work of every period: the iterations summed over its solves never exceed
// their budget, the changes pass theirs by one solve's at most. A
// period that spends its budget tries no shorter horizon and follows the
// last safe plan (PLAN_SOLVER_FAILURE, the budget named).
TEST(PlannerLimits, PeriodBudgetBoundsEveryPeriodOfTheDeferrableStop) {
  Planner unlimited(unbudgeted(Strategy::DeferrableStop));
  const std::vector<LoopRecord> free_run = walk_into_crowd(unlimited);
  const std::vector<std::uint32_t> its = period_sums(free_run, false), chs = period_sums(free_run, true);
  ASSERT_FALSE(its.empty());
  PlannerConfig cfg = unbudgeted(Strategy::DeferrableStop);
  // At the 0.75 quantile of the free walk's periods: some periods spend it.
  cfg.period_budget.max_iterations = static_cast<int>(its[its.size() * 3 / 4]);
  cfg.period_budget.max_active_set_changes = static_cast<int>(chs[chs.size() * 3 / 4]);
  ASSERT_GT(cfg.period_budget.max_iterations, 0);
  ASSERT_LT(cfg.period_budget.max_iterations, static_cast<int>(its.back()));
  Planner planner(cfg);
  const std::vector<LoopRecord> run = walk_into_crowd(planner);
  int spent = 0, followed = 0;
  const Plan* last_safe = nullptr;
  for (std::size_t k = 0; k < run.size(); ++k) {
    const Plan& p = run[k].plan;
    const std::string where = "period " + std::to_string(k) + ": " + to_string(p.status) + " " + p.message;
    EXPECT_LE(p.stats.iterations, static_cast<std::uint32_t>(cfg.period_budget.max_iterations)) << where;
    // A solve checks its limits between its steps, and one step may count
    // several changes (the rows its start violates, a Newton step's): the
    // last solve of a period may pass the changes' rest by its own changes.
    EXPECT_LT(p.stats.active_set_changes,
              static_cast<std::uint32_t>(cfg.period_budget.max_active_set_changes) + p.stats.active_set_changes_max)
        << where;
    const std::string plan_part = p.message.substr(0, p.message.find("no stopping continuation: "));
    if (verified(p.status)) {
      last_safe = &p;
      continue;
    }
    if (contains(plan_part, "period work budget spent") || contains(plan_part, "the rest of solver.period_max_")) {
      ++spent;
      EXPECT_EQ(p.status, PlanStatus::SolverFailure) << where;
      if (contains(p.message, "following the last safe plan")) {
        EXPECT_TRUE(last_safe && follows(p, *last_safe)) << where;
        ++followed;
        continue;
      }
    }
    if (!(last_safe && follows(p, *last_safe))) last_safe = &p;  // a hold or a new stop
  }
  EXPECT_GT(spent, 0);
  EXPECT_GT(followed, 0);
}

// A budget above every period's work changes nothing: the same plans.
TEST(PlannerLimits, PeriodBudgetAboveThePeriodsWorkKeepsThePlans) {
  Planner unlimited(unbudgeted(Strategy::DeferrableStop));
  const std::vector<LoopRecord> free_run = walk_into_crowd(unlimited);
  PlannerConfig cfg = unbudgeted(Strategy::DeferrableStop);
  cfg.period_budget.max_iterations = static_cast<int>(period_sums(free_run, false).back()) + 1;
  cfg.period_budget.max_active_set_changes = static_cast<int>(period_sums(free_run, true).back()) + 1;
  Planner planner(cfg);
  const std::vector<LoopRecord> run = walk_into_crowd(planner);
  ASSERT_EQ(run.size(), free_run.size());
  for (std::size_t k = 0; k < run.size(); ++k) {
    EXPECT_EQ(run[k].plan.status, free_run[k].plan.status) << "period " << k;
    EXPECT_EQ(run[k].plan.message, free_run[k].plan.message) << "period " << k;
    EXPECT_TRUE(same_samples(run[k].plan, free_run[k].plan)) << "period " << k;
  }
}

TEST(PlannerLimits, PeriodBudgetIsNamedWithItsValue) {
  PlannerConfig cfg = unbudgeted(Strategy::DeferrableStop);
  cfg.period_budget.max_iterations = 1;
  const Plan p = first_limited_plan(cfg);
  EXPECT_EQ(p.status, PlanStatus::SolverFailure) << p.message;
  const int N = cfg.mpc.horizon_samples;
  EXPECT_TRUE(contains(p.message, "horizon " + std::to_string(N) +
                                      ": solver stopped at the rest of solver.period_max_iterations = 1 (1 left)"))
      << p.message;
  EXPECT_TRUE(contains(p.message, "collision diagnosis: not solved (period work budget spent)")) << p.message;
  EXPECT_EQ(p.stats.solves, 1u);  // no shorter horizon, no diagnosis
  EXPECT_EQ(p.stats.iterations, 1u);

  cfg = unbudgeted(Strategy::Mitigation);
  cfg.period_budget.max_active_set_changes = 2;
  const Plan q = first_limited_plan(cfg);
  EXPECT_EQ(q.status, PlanStatus::SolverFailure) << q.message;
  EXPECT_TRUE(contains(q.message, "solver stopped at the rest of solver.period_max_active_set_changes = 2 (2 left)"))
      << q.message;
  EXPECT_LE(q.stats.active_set_changes, 2u);
}
