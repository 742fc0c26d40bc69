// The line-search SQP baseline (Algorithm 2, docs/safe_sqp.md) and Algorithm
// 3's trust region with rho (6.42), in the planner's period at table 8.9's
// boxes (80 ms, 30 degrees, tau in [0.05, 0.15] s):
// - every step Algorithm 2 accepts decreases phi_1 (6.17) by at least the
//   Armijo fraction (6.18) of its directional derivative, which is negative;
// - a plan the period publishes from it meets the nonlinear constraints at
//   its own tau* and yaws (checked from the plan alone, sqp_check.hpp) to
//   sqp.tolerance; a problem whose last iterate is not feasible is not
//   published (the period falls back);
// - Algorithm 3 in full halves the box when rho < 1/4, doubles it (capped at
//   the configured width) when rho > 3/4 on a side of the box, and accepts
//   only above eta.
#include "closed_loop.hpp"
#include "sqp_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

constexpr double kArmijo = 1e-4;          // eta of (6.18) in line_search_sqp.cpp
constexpr double kMeritRoundOff = 1e-12;  // relative: phi_1 evaluated twice on the same point
constexpr double kBoxRoundOff = 1e-12;

PlannerConfig table89(SqpMethod method) {
  PlannerConfig c = table_8_9_config();
  c.sqp.method = method;
  return c;
}

struct LineSearchRun {
  int problems = 0, published = 0, feasible = 0, infeasible = 0, corrections = 0, halved = 0;
  std::uint32_t iterations_max = 0;
  double worst = 0.0;
};

// A closed loop of `periods` periods (the robot following each plan's tau),
// the trace of every Newton iteration in `trace`.
LineSearchRun run(PlannerConfig cfg, std::vector<Person> people, const Vec2& v_goal, int periods, SqpTrace& trace) {
  cfg.sqp.trace = &trace;
  Planner planner(cfg);
  LineSearchRun out;
  std::size_t before = 0;  // the trace's size before this period's problems
  velocity_loop(planner, cfg, std::move(people), v_goal, periods, [&](int k, const Plan& p) {
    EXPECT_NE(p.status, PlanStatus::InvalidInput) << "period " << k << ": " << p.message;
    const SqpStats& q = p.sqp;
    if (q.method == "line_search") {
      ++out.problems;
      EXPECT_GE(q.newton_iterations, 1u);
      EXPECT_LE(q.newton_iterations, static_cast<std::uint32_t>(cfg.sqp.max_iterations));
      EXPECT_LE(q.qp_ms, q.total_ms + 1e-9);
      EXPECT_LE(q.factorization_lower_bound, q.factorizations);
      // The trace holds one iterate per Newton iteration of this problem.
      EXPECT_GE(trace.iterates.size() - before, q.newton_iterations);
      EXPECT_TRUE(q.termination == "feasible" || q.termination == "step" || q.termination == "max_iterations" ||
                  q.termination == "line_search" || q.termination == "solver")
          << q.termination;
      if (q.first_feasible_iteration >= 1) {
        ++out.feasible;
        EXPECT_EQ(static_cast<std::uint32_t>(q.first_feasible_iteration), q.newton_iterations);
        EXPECT_EQ(q.termination, "feasible");
      } else {
        ++out.infeasible;
      }
      out.iterations_max = std::max(out.iterations_max, q.newton_iterations);
    }
    // The iterations of this period's problems (the deferrable stop's
    // shorter horizons too): each accepted step meets (6.18).
    for (std::size_t i = before; i < trace.iterates.size(); ++i) {
      const SqpIterate& it = trace.iterates[i];
      if (it.method != SqpMethod::LineSearch) continue;
      if (!it.accepted) continue;
      EXPECT_LT(it.directional_derivative, 0.0) << "period " << k << " iteration " << it.iteration;
      const double alpha = it.correction ? 1.0 : it.alpha;
      EXPECT_GT(alpha, 0.0);
      EXPECT_LE(it.merit_next,
                it.merit + kArmijo * alpha * it.directional_derivative + kMeritRoundOff * std::abs(it.merit))
          << "period " << k << " iteration " << it.iteration;
      out.corrections += it.correction;
      out.halved += !it.correction && it.alpha < 1.0;
    }
    const bool accepted = p.status == PlanStatus::Walking || p.status == PlanStatus::CollisionMitigation ||
                          p.status == PlanStatus::Stopping;
    if (accepted && q.method == "line_search") {
      // Published: the SQP's answer met the constraints (else the period falls back).
      ++out.published;
      EXPECT_GE(q.first_feasible_iteration, 1) << "period " << k;
      const Check c = check_plan(p, cfg);
      EXPECT_LE(c.violation, cfg.sqp.tolerance) << "period " << k << " tau " << p.tau;
      EXPECT_LE(c.duration_error, 1e-12);
      out.worst = std::max(out.worst, c.violation);
    }
    before = trace.iterates.size();
  });
  return out;
}

void print(const char* what, const LineSearchRun& r) {
  std::printf("%-28s %3d problems, %3d feasible, %2d infeasible, %3d published, worst %.2g m, <= %u Newton "
              "iterations, %d corrections, %d halved steps\n",
              what, r.problems, r.feasible, r.infeasible, r.published, r.worst, r.iterations_max, r.corrections,
              r.halved);
}

}  // namespace

TEST(LineSearchSqp, WalkingAloneEveryAcceptedStepMeetsArmijoAndPlansAreFeasible) {
  SqpTrace trace;
  const LineSearchRun r = run(table89(SqpMethod::LineSearch), {}, Vec2(0.5, 0.0), 60, trace);
  print("line search, walking alone", r);
  EXPECT_GT(r.problems, 50);
  EXPECT_GT(r.published, 50);
  // The plain linearization is not exact in tau and theta: iterates after
  // the first are needed (what Safe SQP's rows avoid).
  EXPECT_GT(r.iterations_max, 1u);
}

TEST(LineSearchSqp, CrowdEveryAcceptedStepMeetsArmijoAndPlansAreFeasible) {
  SqpTrace trace;
  const LineSearchRun r =
      run(table89(SqpMethod::LineSearch), walking_crowd(10, -0.5, 0.5, 13), Vec2(0.5, 0.0), 60, trace);
  print("line search, 10 people", r);
  EXPECT_GT(r.problems, 30);
  EXPECT_GT(r.published, 10);
}

// Algorithm 3 with rho: the rules of lines 17-31 hold at every iteration
// that computed rho, and each of halving and doubling happens.
TEST(LineSearchSqp, TrustRegionHalvesOnPoorModelsAndDoublesOnActiveBounds) {
  struct Case {
    const char* what;
    double duration, rotation;
    Vec2 goal;
  };
  int halvings[2] = {0, 0}, doublings[2] = {0, 0}, capped[2] = {0, 0};
  int index = 0;
  for (const Case& c : {Case{"table 8.9", 0.08, 30.0, Vec2(0.3, 0.3)}, Case{"large box", 0.32, 60.0, Vec2(0.5, 0.5)}}) {
    PlannerConfig cfg = table89(SqpMethod::Safe);
    cfg.mpc.step_duration_interval = c.duration;
    cfg.mpc.step_rotation_interval = c.rotation;
    cfg.sqp.stop_at_first_feasible = false;
    SqpTrace trace;
    cfg.sqp.trace = &trace;
    Planner planner(cfg);
    velocity_loop(planner, cfg, {}, c.goal, 40, [](int, const Plan&) {});
    int computed = 0;
    for (std::size_t i = 0; i + 1 < trace.iterates.size(); ++i) {
      const SqpIterate& it = trace.iterates[i];
      const SqpIterate& next = trace.iterates[i + 1];
      EXPECT_LE(it.box_scale, 1.0 + kBoxRoundOff);
      if (!it.rho_computed || next.iteration != it.iteration + 1 || next.box_scale == 0.0) continue;
      ++computed;
      EXPECT_EQ(it.accepted, it.rho > 0.1) << c.what << " rho " << it.rho;
      if (it.rho < 0.25) {
        EXPECT_NEAR(next.box_scale, 0.5 * it.box_scale, kBoxRoundOff) << c.what << " rho " << it.rho;
        ++halvings[index];
      } else if (it.rho > 0.75 && it.box_bound_active) {
        EXPECT_NEAR(next.box_scale, std::min(1.0, 2.0 * it.box_scale), kBoxRoundOff) << c.what << " rho " << it.rho;
        doublings[index] += it.box_scale < 1.0;
        capped[index] += it.box_scale == 1.0;
      } else {
        EXPECT_NEAR(next.box_scale, it.box_scale, kBoxRoundOff) << c.what << " rho " << it.rho;
      }
    }
    std::printf("%-10s %zu iterations, %d with rho and a next one: %d halvings, %d doublings, %d capped at the "
                "configured width\n",
                c.what, trace.iterates.size(), computed, halvings[index], doublings[index], capped[index]);
    ++index;
  }
  // The large box: the first-order model in tau and theta is poor far from the iterate.
  EXPECT_GT(halvings[1], 0);
  // Good agreement on a side of the box: doubled back, and capped at the configured width.
  EXPECT_GT(doublings[0] + doublings[1], 0);
  EXPECT_GT(capped[0] + capped[1], 0);
}
