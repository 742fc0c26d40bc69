// The nonlinear constraints of (7.57) checked from a plan alone (docs/safe_sqp.md):
// the test's own integration of the plan's jerks at its tau, the CoP and CoM
// in the rotated feet of its footsteps, the step placement and the feet
// apart (corners), the capture point in the last foot, the relative
// rotation, the footstep durations N_s tau.
#pragma once

#include "closed_loop.hpp"

#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace safewalk::planner::test {

constexpr double kDegrees = M_PI / 180.0;
constexpr double kTimeEpsilon = 1e-9;  // s

/// Table 8.9's boxes (N_s dtau = 80 ms, 30 degrees) on the shipped
/// configuration with `strategy`, tau in [0.05, 0.15] s.
inline PlannerConfig table_8_9_config(Strategy strategy = Strategy::Mitigation) {
  PlannerConfig c = config_for(strategy);
  c.mpc.step_duration_interval = 0.08;
  c.mpc.step_rotation_interval = 30.0;
  c.mpc.tau_min = 0.05;
  c.mpc.tau_max = 0.15;
  return c;
}

// How far r leaves [-hx, hx] x [ylo, yhi] in the frame (theta) of the foot at f.
inline double outside(const Vec2& r, const Vec2& f, double theta, double hx, double ylo, double yhi) {
  const Vec2 d = r - f;
  const double x = std::cos(theta) * d.x() + std::sin(theta) * d.y();
  const double y = -std::sin(theta) * d.x() + std::cos(theta) * d.y();
  return std::max({0.0, std::abs(x) - hx, ylo - y, y - yhi});
}

// The footstep on the ground at time t (the last one started by then).
inline std::size_t foot_at(const Plan& p, double t) {
  std::size_t j = 0;
  for (std::size_t k = 1; k < p.footsteps.size(); ++k)
    if (p.footsteps[k].start_time <= t + kTimeEpsilon) j = k;
  return j;
}

// The worst violation of the robot's nonlinear constraints by the plan at
// its own tau and yaws: CoP in the foot (7.11a), CoM region (7.11b), step
// placement and the two feet apart (7.11c), capture point in the last foot
// (7.54), the relative rotation; and how far its samples are from the
// test's own integration of its jerks.
struct Check {
  double violation = 0.0;
  double state_error = 0.0;
  double duration_error = 0.0;  // previewed footsteps last N_s tau
};

inline Check check_plan(const Plan& p, const PlannerConfig& c) {
  const auto& R = c.robot;
  const double tau = p.tau, w2 = R.omega() * R.omega();
  Check out;
  Vec2 pos = p.samples[0].com, vel = p.samples[0].com_velocity, acc = p.samples[0].com_acceleration;
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    const PlanSample& s = p.samples[i];
    if (i > 0) {
      const Vec2 j = p.samples[i - 1].jerk;
      pos += tau * vel + tau * tau / 2 * acc + tau * tau * tau / 6 * j;
      vel += tau * acc + tau * tau / 2 * j;
      acc += tau * j;
      out.state_error = std::max({out.state_error, (pos - s.com).norm(), (vel - s.com_velocity).norm(),
                                  (acc - s.com_acceleration).norm(),
                                  std::abs(s.time - (p.samples[0].time + static_cast<double>(i) * tau))});
    }
    const std::size_t k = foot_at(p, s.time);
    const Footstep& f = p.footsteps[k];
    const Vec2 cop = pos - acc / w2;
    if (i > 0) {
      out.violation = std::max(out.violation, outside(cop, f.position, f.theta, R.foot_length / 2, -R.foot_width / 2,
                                                      R.foot_width / 2));
      const bool left = f.side == Side::Left;
      out.violation = std::max(out.violation, outside(pos, f.position, f.theta, R.stride_L / 2,
                                                      left ? -R.stride_W : 0.0, left ? 0.0 : R.stride_W));
    }
    if (i + 1 == p.samples.size())
      out.violation = std::max(out.violation, outside(pos + vel / R.omega(), f.position, f.theta, R.foot_length / 2,
                                                      -R.foot_width / 2, R.foot_width / 2));
  }
  for (std::size_t k = 1; k < p.footsteps.size(); ++k) {
    const Footstep& a = p.footsteps[k - 1];
    const Footstep& b = p.footsteps[k];
    const double sign = a.side == Side::Left ? -1.0 : 1.0;
    const auto lateral = [&](const Vec2& q) {
      const Vec2 d = q - a.position;
      return sign * (-std::sin(a.theta) * d.x() + std::cos(a.theta) * d.y());
    };
    out.violation = std::max(out.violation, R.foot_width + R.d0 - lateral(b.position));
    for (const double cx : {-R.foot_length / 2, R.foot_length / 2})
      for (const double cy : {-R.foot_width / 2, R.foot_width / 2}) {
        const Vec2 corner = b.position + cx * Vec2(std::cos(b.theta), std::sin(b.theta)) +
                            cy * Vec2(-std::sin(b.theta), std::cos(b.theta));
        out.violation = std::max(out.violation, R.foot_width / 2 + R.d0 - lateral(corner));
      }
    out.violation =
        std::max(out.violation, std::abs(b.theta - a.theta) - c.mpc.step_rotation_interval * kDegrees - 1e-12);
    out.duration_error = std::max(out.duration_error, std::abs(b.duration - c.mpc.samples_per_step * tau));
  }
  return out;
}

// A closed loop of `periods` periods at the goal velocity v_goal, the robot
// following each plan's tau, the people walking on: on_plan(k, plan) after
// each plan (k from 0).
template <class OnPlan>
void velocity_loop(Planner& planner, const PlannerConfig& cfg, std::vector<Person> people, const Vec2& v_goal,
                   int periods, OnPlan on_plan) {
  WalkGoal g;
  g.mode = GoalMode::Velocity;
  g.velocity = v_goal;
  EXPECT_EQ(planner.set_goal(g), "");
  RobotState s = standing_state();
  for (int k = 0; k < periods; ++k) {
    EXPECT_EQ(observe(planner, people, static_cast<std::uint64_t>(k), s.stamp), "");
    const Plan& p = planner.plan(s);
    on_plan(k, p);
    advance(s, p, cfg);
    const double dt = p.tau > 0.0 ? p.tau : cfg.mpc.tau;
    for (Person& m : people) m.position += dt * m.velocity;
  }
}

}  // namespace safewalk::planner::test
