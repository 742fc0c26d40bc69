// The planner in closed loop (receding horizon, support-foot switches): its
// acceptance figures (speed tracking, the speed cap, reaching a goal) and
// its determinism.
#include "closed_loop.hpp"
#include "problem.hpp"

#include <cstdio>

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

// (7.11a) and (7.11b) for a state and its support foot, from the equations.
void expect_state_feasible(const RobotState& s, const PlannerConfig& c, double tol = 1e-6) {
  const double w2 = c.robot.omega() * c.robot.omega();
  const Vec2 p = s.com - s.com_acceleration / w2;
  const double ct = std::cos(s.support.theta), st = std::sin(s.support.theta);
  auto to_foot = [&](const Vec2& v) {
    const Vec2 d = v - s.support.position;
    return Vec2(ct * d.x() + st * d.y(), -st * d.x() + ct * d.y());
  };
  const Vec2 pf = to_foot(p), cf = to_foot(s.com);
  EXPECT_LE(std::abs(pf.x()), 0.5 * c.robot.foot_length + tol) << "CoP outside the foot at t=" << s.stamp;
  EXPECT_LE(std::abs(pf.y()), 0.5 * c.robot.foot_width + tol) << "CoP outside the foot at t=" << s.stamp;
  EXPECT_LE(std::abs(cf.x()), 0.5 * c.robot.stride_L + tol) << "CoM outside its region at t=" << s.stamp;
  if (s.support.side == Side::Left) {
    EXPECT_LE(cf.y(), tol);
    EXPECT_GE(cf.y(), -c.robot.stride_W - tol);
  } else {
    EXPECT_GE(cf.y(), -tol);
    EXPECT_LE(cf.y(), c.robot.stride_W + tol);
  }
}

double mean_speed_after(const std::vector<LoopRecord>& run, double t0) {
  double sum = 0;
  int n = 0;
  for (const auto& r : run)
    if (r.state.stamp >= t0) {
      sum += r.state.com_velocity.x();
      ++n;
    }
  return n ? sum / n : 0.0;
}

}  // namespace

TEST(Planner, TracksThreeTenthsWithinFivePercentAndRespectsConstraints) {
  const PlannerConfig cfg = default_config();
  Planner planner(cfg);
  ASSERT_EQ(planner.set_goal(velocity_goal(0.3)), "");
  const auto run = run_loop(planner, standing_state(), 200);  // 20 s
  for (const auto& r : run) {
    EXPECT_EQ(r.plan.state_seq, r.state.seq);
    EXPECT_EQ(r.plan.status, PlanStatus::Walking) << r.plan.message;
    ASSERT_EQ(r.plan.samples.size(), 19u);
    expect_state_feasible(r.state, cfg);
  }
  const double v = mean_speed_after(run, 3.0);
  RecordProperty("mean_speed_0_3", std::to_string(v));
  std::printf("mean speed after 3 s with a 0.3 m/s reference: %.4f m/s\n", v);
  EXPECT_NEAR(v, 0.3, 0.015) << "mean speed after 3 s";
}

// The largest mean forward speed our formulation allows with fixed 0.8 s
// steps: level 1 = every constraint of the walking problem (7.11a-c, 7.54) over
// a long horizon from rest, level 2 = walk as far as possible (c_x(N) >= 1000,
// unattainable); the speed is averaged over the middle steps (steady gait).
double speed_cap(const PlannerConfig& base) {
  PlannerConfig cfg = base;
  cfg.mpc.horizon_samples = 96;  // 12 steps
  ProblemBuilder b(cfg, Hierarchy::PassiveSafety, 0);
  PeriodData d;
  d.support = standing_state().support;
  d.active_horizon = cfg.mpc.horizon_samples;
  d.velocity_ref.assign(cfg.mpc.horizon_samples + 1, Vec2::Zero());
  d.obstacles.assign(cfg.mpc.horizon_samples + 1, SampleHalfspace{});
  b.build(d);
  const int N = cfg.mpc.horizon_samples;
  safewalk::solver::Problem p;
  p.num_variables = b.num_variables();
  p.levels.push_back(b.problem().levels[0]);
  safewalk::solver::Level far;
  far.A = Eigen::MatrixXd::Zero(1, p.num_variables);
  far.A.block(0, 0, 1, N) = cfg.mpc.jerk_unit * b.prediction().G_pos.row(N);
  far.lb = Eigen::VectorXd::Constant(1, 1000.0);
  far.ub = Eigen::VectorXd::Constant(1, safewalk::solver::kInfinity);
  p.levels.push_back(far);
  safewalk::solver::Settings st;
  st.regularization = 1e-6;
  safewalk::solver::LexLsSolver solver(st);
  const auto& r = solver.solve(p);
  EXPECT_EQ(r.info.status, safewalk::solver::Status::Solved);
  EXPECT_LT(r.squared_norm[0], 1e-12);  // feasible
  const auto& P = b.prediction();
  Eigen::VectorXd x;
  b.physical(r.x, x);
  const int i0 = 3 * cfg.mpc.samples_per_step, i1 = 9 * cfg.mpc.samples_per_step;
  const double x0 = P.G_pos.row(i0).dot(x.head(N)), x1 = P.G_pos.row(i1).dot(x.head(N));
  return (x1 - x0) / ((i1 - i0) * cfg.mpc.tau);
}

// Mean speed after 3 s of a 20 s closed-loop walk with reference vx.
double closed_loop_speed(const PlannerConfig& cfg, double vx) {
  Planner planner(cfg);
  EXPECT_EQ(planner.set_goal(velocity_goal(vx)), "");
  const auto run = run_loop(planner, standing_state(), 200);
  for (const auto& r : run) {
    EXPECT_EQ(r.plan.status, PlanStatus::Walking) << r.plan.message;
    expect_state_feasible(r.state, cfg);
  }
  return mean_speed_after(run, 3.0);
}

TEST(Planner, HalfMeterPerSecondWalksAtTheCapWithoutFalling) {
  const PlannerConfig cfg = default_config();
  // The caps of the formulation (docs/planner.md):
  //  (a) smooth gait: the CoM crosses its region (7.11b), L long, in the
  //      N_s - 1 sampling intervals of a step, and goes on for one interval
  //      into the next step: v = L / ((N_s - 1) tau)  (= 0.4286 m/s);
  //  (b) open loop, sampled constraints, jerk unbounded (QP above): higher,
  //      reached only by a jerky gait that leaves the region between samples;
  //  (c) the MPC pushed by an unreachable reference (2 m/s): shows (b).
  const double smooth_cap = cfg.robot.stride_L / ((cfg.mpc.samples_per_step - 1) * cfg.mpc.tau);
  const double open_cap = speed_cap(cfg);
  const double pushed = closed_loop_speed(cfg, 2.0);
  const double v = closed_loop_speed(cfg, 0.5);
  RecordProperty("speed_cap_smooth", std::to_string(smooth_cap));
  RecordProperty("speed_cap_open_loop", std::to_string(open_cap));
  RecordProperty("speed_pushed_2mps", std::to_string(pushed));
  RecordProperty("mean_speed_0_5", std::to_string(v));
  std::printf("speed cap, smooth gait L/((N_s-1) tau): %.4f m/s\n", smooth_cap);
  std::printf("speed cap, open loop (long horizon, sampled constraints, jerk unbounded): %.4f m/s\n", open_cap);
  std::printf("mean speed with an unreachable 2 m/s reference (jerky gait): %.4f m/s\n", pushed);
  std::printf("mean speed after 3 s with a 0.5 m/s reference: %.4f m/s (%.1f%% of the smooth cap)\n", v,
              100 * v / smooth_cap);
  EXPECT_GT(open_cap, smooth_cap);
  EXPECT_LT(open_cap, 0.5);
  EXPECT_LE(pushed, open_cap + 1e-6);
  EXPECT_NEAR(v, smooth_cap, 0.05 * smooth_cap) << "the robot must walk at the cap, within 5%";
}

TEST(Planner, ReachesAGoalFiveMetresAheadAndStopsCapturable) {
  const PlannerConfig cfg = default_config();
  Planner planner(cfg);
  WalkGoal g;
  g.mode = GoalMode::Position;
  g.seq = 7;
  g.position = Vec2(5.0, 0.0);
  g.max_speed = 0.5;
  ASSERT_EQ(planner.set_goal(g), "");
  const auto run = run_loop(planner, standing_state(), 300);
  bool reached = false;
  for (const auto& r : run) {
    EXPECT_EQ(r.plan.state_seq, r.state.seq);
    expect_state_feasible(r.state, cfg);
    if ((r.state.com - g.position).norm() < cfg.goal.position_tolerance &&
        r.state.com_velocity.norm() < cfg.goal.stop_speed) {
      reached = true;
      // capture point inside the support foot
      const Vec2 xi = r.state.com + r.state.com_velocity / cfg.robot.omega();
      const Vec2 d = xi - r.state.support.position;
      EXPECT_LE(std::abs(d.x()), 0.5 * cfg.robot.foot_length + 1e-6);
      EXPECT_LE(std::abs(d.y()), 0.5 * cfg.robot.foot_width + 1e-6);
      EXPECT_EQ(r.plan.status, PlanStatus::GoalReached);
      EXPECT_EQ(r.plan.goal_fate, GoalFate::Accepted);
      EXPECT_EQ(r.plan.goal_seq, g.seq);
      break;
    }
  }
  EXPECT_TRUE(reached) << "final CoM " << run.back().state.com.transpose();
}

TEST(Planner, SameInputsGiveIdenticalPlans) {
  const PlannerConfig cfg = default_config();
  Planner a(cfg), b(cfg);
  a.set_goal(velocity_goal(0.4));
  b.set_goal(velocity_goal(0.4));
  const auto ra = run_loop(a, standing_state(), 40);
  const auto rb = run_loop(b, standing_state(), 40);
  for (std::size_t k = 0; k < ra.size(); ++k)
    for (std::size_t i = 0; i < ra[k].plan.samples.size(); ++i)
      ASSERT_EQ(ra[k].plan.samples[i].jerk, rb[k].plan.samples[i].jerk);
}

