// Safe SQP in the planner's period (docs/safe_sqp.md): with the intervals of
// the thesis's tables 8.7 (40 ms) and 8.8 (30 degrees), every plan the
// period accepts without relaxation meets the nonlinear constraints of
// (7.57) at its own tau* and yaws, checked here from the plan alone (the
// states integrated from its jerks, the feet of its footsteps); the
// counters of SqpStats are consistent; the robot follows the plans' tau.
#include "closed_loop.hpp"
#include "sqp_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

constexpr double kNonlinearTolerance = 1e-9;  // m: "meets the nonlinear constraints"
constexpr double kStateTolerance = 1e-9;      // m, m/s, m/s^2: the plan's samples against the test's integration

// The table's interval on the shipped configuration, tau in [0.05, 0.15] s.
PlannerConfig table_config(Strategy s, double duration_interval, double rotation_interval) {
  PlannerConfig c = config_for(s);
  c.mpc.step_duration_interval = duration_interval;
  c.mpc.step_rotation_interval = rotation_interval;
  c.mpc.tau_min = 0.05;
  c.mpc.tau_max = 0.15;
  return c;
}

// Section 8.3's crowds (closed_loop.hpp).
std::vector<Person> crowd(int m, double vx, double sigma, std::uint64_t seed) {
  return walking_crowd(m, vx, sigma, seed);
}

struct LoopRun {
  int plans = 0, checked = 0, relaxed = 0;
  double worst = 0.0, state_error = 0.0, duration_error = 0.0;
  double tau_lo = 1e9, tau_hi = 0.0;
  double yaw_change = 0.0;  // largest |theta| of a footstep from the first support's
  double min_vx = 0.0;      // most backward planned CoM velocity
  double fastest_back = 0.0;  // most backward mean CoM velocity of a plan over its horizon, (c_N - c_0) / (N tau)
  std::uint32_t iterations_max = 0;
};

// A closed loop of `periods` periods, the robot following each plan's tau.
LoopRun run(const PlannerConfig& cfg, std::vector<Person> people, const Vec2& v_goal, int periods) {
  Planner planner(cfg);
  LoopRun r;
  velocity_loop(planner, cfg, std::move(people), v_goal, periods, [&](int k, const Plan& p) {
    EXPECT_NE(p.status, PlanStatus::InvalidInput) << "period " << k << ": " << p.message;
    EXPECT_NE(p.status, PlanStatus::SolverFailure) << "period " << k << ": " << p.message;
    const SqpStats& q = p.sqp;
    if (q.method == "safe") {
      ++r.plans;
      // The counters.
      EXPECT_GE(q.newton_iterations, 1u);
      EXPECT_LE(q.newton_iterations, static_cast<std::uint32_t>(cfg.sqp.max_iterations));
      EXPECT_LE(q.factorization_lower_bound, q.factorizations);
      EXPECT_TRUE(q.termination == "feasible" || q.termination == "step" || q.termination == "max_iterations" ||
                  q.termination == "solver")
          << q.termination;
      if (q.first_feasible_iteration >= 1) {
        EXPECT_LE(static_cast<std::uint32_t>(q.first_feasible_iteration), q.newton_iterations);
        // Section 8.3: the iterations stop at the first feasible iterate.
        EXPECT_EQ(static_cast<std::uint32_t>(q.first_feasible_iteration), q.newton_iterations);
        EXPECT_EQ(q.termination, "feasible");
      }
      EXPECT_LE(q.qp_ms, q.total_ms + 1e-9);
      r.relaxed += q.relaxed;
      r.iterations_max = std::max(r.iterations_max, q.newton_iterations);
    }
    const bool accepted = p.status == PlanStatus::Walking || p.status == PlanStatus::CollisionMitigation ||
                          p.status == PlanStatus::Stopping;
    if (accepted && q.method == "safe" && !q.relaxed && q.first_feasible_iteration >= 1 && !p.samples.empty()) {
      ++r.checked;
      EXPECT_GE(p.tau, cfg.mpc.tau_min - 1e-12);
      EXPECT_LE(p.tau, cfg.mpc.tau_max + 1e-12);
      const Check c = check_plan(p, cfg);
      EXPECT_LE(c.violation, kNonlinearTolerance) << "period " << k << " tau " << p.tau;
      EXPECT_LE(c.state_error, kStateTolerance) << "period " << k;
      EXPECT_LE(c.duration_error, 1e-12) << "period " << k;
      r.worst = std::max(r.worst, c.violation);
      r.state_error = std::max(r.state_error, c.state_error);
      r.duration_error = std::max(r.duration_error, c.duration_error);
      r.tau_lo = std::min(r.tau_lo, p.tau);
      r.tau_hi = std::max(r.tau_hi, p.tau);
      for (const Footstep& f : p.footsteps) r.yaw_change = std::max(r.yaw_change, std::abs(f.theta));
      for (const PlanSample& ps : p.samples) r.min_vx = std::min(r.min_vx, ps.com_velocity.x());
    }
    if (p.samples.size() > 1) {  // every plan, fixed timing's too
      const double span = p.samples.back().time - p.samples.front().time;
      r.fastest_back = std::min(r.fastest_back, (p.samples.back().com.x() - p.samples.front().com.x()) / span);
    }
  });
  return r;
}

void print(const char* what, const LoopRun& r) {
  std::printf("%-34s %3d plans, %3d checked, %2d relaxed, worst %.2g m, states %.2g, tau [%.4f, %.4f] s, "
              "|yaw| <= %.1f deg, min v_x %.3f m/s, <= %u Newton iterations\n",
              what, r.plans, r.checked, r.relaxed, r.worst, r.state_error, r.tau_lo, r.tau_hi, r.yaw_change / kDegrees,
              r.min_vx, r.iterations_max);
}

}  // namespace

TEST(SafeSqp, Table87DurationIntervalPlansMeetTheNonlinearConstraints) {
  const PlannerConfig cfg = table_config(Strategy::Mitigation, 0.04, 0.0);
  const LoopRun alone = run(cfg, {}, Vec2(0.5, 0.0), 60);
  print("table 8.7, walking alone", alone);
  EXPECT_GT(alone.checked, 50);
  const LoopRun among = run(cfg, crowd(16, -1.5, 0.4, 11), Vec2(0.5, 0.0), 60);
  print("table 8.7, 16 people at -1.5 m/s", among);
  EXPECT_GT(among.checked, 10);
}

TEST(SafeSqp, Table88RotationIntervalPlansMeetTheNonlinearConstraints) {
  const PlannerConfig cfg = table_config(Strategy::Mitigation, 0.0, 30.0);
  const LoopRun turning = run(cfg, {}, Vec2(0.3, 0.3), 60);  // walking at 45 degrees: the feet turn
  print("table 8.8, walking at 45 degrees", turning);
  EXPECT_GT(turning.checked, 50);
  EXPECT_GT(turning.yaw_change, 10 * kDegrees);
  const LoopRun among = run(cfg, crowd(20, -0.5, 0.5, 12), Vec2(0.5, 0.0), 60);
  print("table 8.8, 20 people at -0.5 m/s", among);
  EXPECT_GT(among.checked, 10);
}

TEST(SafeSqp, Table89BothIntervalsPlansMeetTheNonlinearConstraints) {
  const PlannerConfig cfg = table_config(Strategy::Mitigation, 0.08, 30.0);
  const LoopRun turning = run(cfg, {}, Vec2(0.3, 0.3), 60);
  print("table 8.9, walking at 45 degrees", turning);
  EXPECT_GT(turning.checked, 50);
  const LoopRun among = run(cfg, crowd(10, -0.5, 0.5, 13), Vec2(0.5, 0.0), 60);
  print("table 8.9, 10 people", among);
  EXPECT_GT(among.checked, 10);
}

// sqp.warm_start two_steps (8.2)-(8.3) starts the first QP of a period from
// the problem two physical steps back: the same plans as the shifted guess
// (each QP's optimum does not depend on its guess) with fewer active-set
// changes once the walk is periodic.
TEST(SafeSqp, TwoStepsWarmStartGivesTheSamePlans) {
  PlannerConfig shifted = table_config(Strategy::Mitigation, 0.0, 30.0);
  PlannerConfig two = shifted;
  two.sqp.warm_start = SqpWarmStart::TwoSteps;
  Planner a(shifted), b(two);
  a.set_goal(velocity_goal(0.5));
  b.set_goal(velocity_goal(0.5));
  RobotState s = standing_state();
  std::uint64_t changes_a = 0, changes_b = 0;
  double worst = 0.0;
  constexpr int kPeriods = 120;
  for (int k = 0; k < kPeriods; ++k) {
    const Plan pa = a.plan(s);
    const Plan& pb = b.plan(s);
    ASSERT_EQ(pa.samples.size(), pb.samples.size()) << "period " << k << ": " << pa.message << " | " << pb.message;
    for (std::size_t i = 0; i < pa.samples.size(); ++i)
      worst = std::max(worst, (pa.samples[i].com - pb.samples[i].com).norm());
    EXPECT_NEAR(pa.tau, pb.tau, 1e-9);
    changes_a += pa.sqp.factorizations;
    changes_b += pb.sqp.factorizations;
    advance(s, pa, shifted);
  }
  std::printf("shifted %llu, two_steps %llu active-set changes over %d periods; plans differ by %.2g m\n",
              static_cast<unsigned long long>(changes_a), static_cast<unsigned long long>(changes_b), kPeriods, worst);
  EXPECT_LE(worst, 1e-7);
}

// With the thesis's terminal constraint (7.54) only (mpc.terminal_rest
// false: the rest rows freeze tau, docs/safe_sqp.md), Safe SQP shortens the
// steps to back away from a fast crowd: its plans' mean backward speed
// exceeds fixed timing's by more than 0.05 m/s and fixed timing's open-loop
// cap (docs/planner.md, "The speed cap": 0.489 m/s at tau = 0.1 s).
TEST(SafeSqp, FastCrowdIsEscapedFasterThanTheFixedTimingCap) {
  constexpr double kFixedOpenLoopCap = 0.4889;  // m/s
  constexpr double kMargin = 0.05;              // m/s
  PlannerConfig fixed = config_for(Strategy::Mitigation);
  fixed.mpc.terminal_rest = false;
  PlannerConfig safe = table_config(Strategy::Mitigation, 0.04, 0.0);
  safe.mpc.terminal_rest = false;
  for (std::uint64_t seed : {11u, 21u, 31u}) {
    // The robot walks at 0.5 m/s into 16 people at -1.5 m/s (table 8.7's crowd).
    const std::vector<Person> people = crowd(16, -1.5, 0.4, seed);
    const LoopRun a = run(fixed, people, Vec2(0.5, 0.0), 60), b = run(safe, people, Vec2(0.5, 0.0), 60);
    std::printf("seed %llu: fixed timing %.3f m/s, Safe SQP %.3f m/s (tau down to %.4f s)\n",
                static_cast<unsigned long long>(seed), a.fastest_back, b.fastest_back, b.tau_lo);
    EXPECT_LT(b.fastest_back, a.fastest_back - kMargin) << "seed " << seed;
    EXPECT_LT(b.fastest_back, -kFixedOpenLoopCap) << "seed " << seed;
    EXPECT_LT(b.tau_lo, safe.mpc.tau);
  }
}

// With variable tau the phase on the support foot is a count of samples: a
// state whose time left on its foot is no whole number of samples of the
// last plan's tau (nor of mpc.tau) is refused, naming the field.
TEST(SafeSqp, AStateOffTheLastPlansTimingIsInvalidInput) {
  const PlannerConfig cfg = table_config(Strategy::Mitigation, 0.08, 30.0);
  Planner planner(cfg);
  planner.set_goal(velocity_goal(0.5));
  RobotState s = standing_state();
  for (int k = 0; k < 12; ++k) {  // into the walk: the plans' tau moves off 0.1 s
    const Plan& p = planner.plan(s);
    ASSERT_EQ(p.status, PlanStatus::Walking) << p.message;
    advance(s, p, cfg);
  }
  RobotState off = s;
  off.step_elapsed += 0.033;  // 0.033 s: a third of a sample
  const Plan& bad = planner.plan(off);
  EXPECT_EQ(bad.status, PlanStatus::InvalidInput);
  EXPECT_NE(bad.message.find("state.support.duration"), std::string::npos) << bad.message;
  EXPECT_NE(bad.message.find("not a whole number of samples"), std::string::npos) << bad.message;
  // The state on the plans' timing is planned.
  EXPECT_EQ(planner.plan(s).status, PlanStatus::Walking);
}
