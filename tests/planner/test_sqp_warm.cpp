// Safe SQP's warm start and work budget (docs/safe_sqp.md, "Counters",
// "Rejected iterations", "Work budget"): walking alone at table 8.9's boxes
// with the periodic guess (8.2)-(8.3) the factorization lower bound reaches
// 0 once the walk is periodic and most problems need at most one
// factorization; a QP started from its own answer changes nothing; the
// period's budget ends it with a feasible plan and says so.
#include "closed_loop.hpp"
#include "sqp.hpp"
#include "sqp_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <cstdio>
#include <random>
#include <vector>

using namespace safewalk::planner;
using namespace safewalk::planner::test;
namespace solver = safewalk::solver;

namespace {

constexpr int kPeriods = 200;           // 20 s at about 0.1 s
constexpr int kSettled = 60;            // problems before the walk alone is periodic (the thesis: about 50)
constexpr double kNonlinearTolerance = 1e-9;  // m: "meets the nonlinear constraints"

PlannerConfig table_8_9(SqpWarmStart w) {
  PlannerConfig c = table_8_9_config();
  c.sqp.warm_start = w;
  return c;
}

struct Counts {
  int problems = 0, at_most_one = 0, bound_zero = 0, equal_to_bound = 0;
};

// Figure 8.4's run: walking alone at 0.5 m/s; counters of the problems after kSettled.
Counts walk_alone(const PlannerConfig& cfg) {
  Planner planner(cfg);
  Counts n;
  velocity_loop(planner, cfg, {}, Vec2(0.5, 0.0), kPeriods, [&](int k, const Plan& p) {
    const SqpStats& q = p.sqp;
    ASSERT_EQ(q.method, "safe") << "period " << k;
    EXPECT_EQ(q.first_feasible_iteration, 1) << "period " << k;  // the thesis: 100% after one iteration
    EXPECT_LE(q.factorization_lower_bound, q.factorizations) << "period " << k;
    const Check c = check_plan(p, cfg);
    EXPECT_LE(c.violation, kNonlinearTolerance) << "period " << k;
    if (k < kSettled) return;
    ++n.problems;
    n.at_most_one += q.factorizations <= 1;
    n.bound_zero += q.factorization_lower_bound == 0;
    n.equal_to_bound += q.factorizations == q.factorization_lower_bound;
  });
  return n;
}

TEST(SqpWarm, PeriodicWalkAloneReachesTheLowerBoundOfZero) {
  const Counts two = walk_alone(table_8_9(SqpWarmStart::TwoSteps));
  const Counts shifted = walk_alone(table_8_9(SqpWarmStart::Shifted));
  std::printf("walking alone, problems %d..%d: two_steps lower bound 0 in %d of %d, at most one factorization %d, "
              "factorizations = lower bound %d; shifted: %d, %d, %d\n",
              kSettled, kPeriods - 1, two.bound_zero, two.problems, two.at_most_one, two.equal_to_bound,
              shifted.bound_zero, shifted.at_most_one, shifted.equal_to_bound);
  // The thesis (figure 8.4): the lower bound 0 once periodic, 65% of the
  // problems with at most one factorization.
  EXPECT_GE(two.bound_zero, two.problems * 3 / 4);
  EXPECT_GE(two.at_most_one, two.problems * 65 / 100);
  // The guess that is the answer costs nothing beyond its lower bound.
  EXPECT_GE(two.equal_to_bound, two.bound_zero);
  // The shifted guess (one sample on) is never the answer: the identification
  // phase names the set anew every problem.
  EXPECT_LT(shifted.at_most_one, shifted.problems / 10);
}

// A lexicographic problem of the planner's shape (hard rows, then a least-
// squares objective of n equalities): solved cold, then from its own
// active set with a point moved by `shift` (an answer of a nearly equal
// problem), certified (WarmStart::certify): no active-set change, the same
// answer, and activations_needed 0.
TEST(SqpWarm, GuessThatIsTheAnswerNeedsNoChange) {
  constexpr int n = 12, m = 40;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  solver::Problem pb;
  pb.num_variables = n;
  solver::Level hard, objective;
  hard.A.resize(m, n);
  hard.lb.resize(m);
  hard.ub.resize(m);
  for (int r = 0; r < m; ++r) {
    for (int c = 0; c < n; ++c) hard.A(r, c) = g(rng);
    hard.lb(r) = -std::numeric_limits<double>::infinity();
    hard.ub(r) = 1.0 + 0.1 * g(rng);
  }
  objective.A = Eigen::MatrixXd::Identity(n, n);
  objective.lb.resize(n);
  for (int c = 0; c < n; ++c) objective.lb(c) = 3.0 * g(rng);  // a target outside the polytope
  objective.ub = objective.lb;
  pb.levels = {hard, objective};
  solver::LexLsSolver lexls;
  const solver::Result cold = lexls.solve(pb, solver::WarmStart{});
  ASSERT_EQ(cold.info.status, solver::Status::Solved);
  int held = 0;
  for (solver::Bound b : cold.active_set.rows[0]) held += b == solver::Bound::Upper;
  ASSERT_GE(held, 2);  // a guess worth the name
  Eigen::VectorXd x = cold.x;
  for (int c = 0; c < n; ++c) x(c) += 1e-3 * g(rng);  // misses the held rows by about a millimetre
  const solver::ActiveSet guess = cold.active_set;
  const solver::Result warm = lexls.solve(pb, solver::WarmStart{&guess, &x, true});
  ASSERT_EQ(warm.info.status, solver::Status::Solved);
  EXPECT_EQ(warm.info.active_set_changes, 0);
  EXPECT_EQ(activations_needed(&guess, warm.active_set), 0u);
  EXPECT_LE((warm.x - cold.x).cwiseAbs().maxCoeff(), 1e-9);
}

struct CrowdRun {
  int plans = 0, budget = 0, checked = 0;
  std::uint32_t most_iterations = 0;
  double worst = 0.0;
};

// 16 oncoming people (the bench's crowd), table 8.9's boxes.
CrowdRun crowd_run(const PlannerConfig& cfg) {
  Planner planner(cfg);
  CrowdRun r;
  velocity_loop(planner, cfg, oncoming_crowd(16, 1), Vec2(0.5, 0.0), kPeriods, [&](int k, const Plan& p) {
    EXPECT_NE(p.status, PlanStatus::SolverFailure) << "period " << k;
    const SqpStats& q = p.sqp;
    if (q.method != "safe") return;
    ++r.plans;
    r.most_iterations = std::max(r.most_iterations, q.newton_iterations);
    if (q.termination == "budget") {
      ++r.budget;
      // The budget ends the period after the iteration that spent it: the
      // last resort follows at once (the fixed problem, feasible here).
      EXPECT_EQ(q.newton_iterations, 2u) << "period " << k;
      EXPECT_EQ(q.first_feasible_iteration, 2) << "period " << k;
    }
    if (q.first_feasible_iteration >= 1 && !q.relaxed && !p.samples.empty() &&
        (p.status == PlanStatus::Walking || p.status == PlanStatus::CollisionMitigation)) {
      ++r.checked;
      r.worst = std::max(r.worst, check_plan(p, cfg).violation);
    }
  });
  return r;
}

TEST(SqpWarm, RejectedIteratesWithoutProgressGoToTheLastResort) {
  // Without a budget, a period ends within 4 Newton iterations: a rejected
  // iterate whose violation the halved box did not lower goes to the last
  // resort next (9 halvings did before, reaching 10 iterations).
  const PlannerConfig cfg = table_8_9(SqpWarmStart::TwoSteps);
  const CrowdRun r = crowd_run(cfg);
  std::printf("16 people: %d plans, %d checked, worst %.2g m, at most %u Newton iterations\n", r.plans, r.checked,
              r.worst, r.most_iterations);
  EXPECT_GT(r.checked, r.plans / 2);
  EXPECT_LE(r.worst, kNonlinearTolerance);
  EXPECT_LE(r.most_iterations, 5u);
  EXPECT_EQ(r.budget, 0);
}

TEST(SqpWarm, TheBudgetEndsAPeriodWithAFeasiblePlan) {
  PlannerConfig cfg = table_8_9(SqpWarmStart::TwoSteps);
  cfg.sqp.period_changes = 1;  // spent by any QP that changes the active set
  const CrowdRun r = crowd_run(cfg);
  std::printf("16 people, budget of 1 change: %d plans, %d ended by the budget, %d checked, worst %.2g m, "
              "at most %u Newton iterations\n",
              r.plans, r.budget, r.checked, r.worst, r.most_iterations);
  EXPECT_GT(r.budget, 0);
  // At most the iteration that spent the budget and the last resort.
  EXPECT_LE(r.most_iterations, 2u);
  EXPECT_LE(r.worst, kNonlinearTolerance);
}

}  // namespace
