// A minimal robot for planner tests: applies the first jerk of each plan for
// tau with the closed form and switches the support foot when a step ends.
// (The full simulator is sim/; this keeps planner tests free of it.)
#pragma once

#include "model.hpp"
#include "safewalk/planner/planner.hpp"

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace safewalk::planner::test {

/// The shipped configuration (config/server.yaml), with strategy `s`.
inline PlannerConfig config_for(Strategy s) {
  PlannerConfig c = load_config(std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml");
  c.strategy = s;
  return c;
}
/// The shipped configuration as it is.
inline PlannerConfig default_config() { return load_config(std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml"); }

inline WalkGoal velocity_goal(double vx) {
  WalkGoal g;
  g.mode = GoalMode::Velocity;
  g.velocity = Vec2(vx, 0);
  return g;
}

struct LoopRecord {
  RobotState state;
  Plan plan;
};

inline RobotState standing_state() {
  RobotState s;
  s.support.position = Vec2(0.0, 0.05);
  s.support.side = Side::Left;
  s.support.duration = 0.8;
  return s;
}

/// Advances `s` by one period of the plan's tau following `plan` (its first jerk).
inline void advance(RobotState& s, const Plan& plan, const PlannerConfig& cfg) {
  const double tau = plan.tau > 0.0 ? plan.tau : cfg.mpc.tau;  // the plan's period (Safe SQP: its tau)
  const Vec2 jerk = plan.samples.empty() ? Vec2::Zero() : plan.samples.front().jerk;
  AxisState x(s.com.x(), s.com_velocity.x(), s.com_acceleration.x());
  AxisState y(s.com.y(), s.com_velocity.y(), s.com_acceleration.y());
  x = integrate(x, jerk.x(), tau);
  y = integrate(y, jerk.y(), tau);
  s.com = {x(0), y(0)};
  s.com_velocity = {x(1), y(1)};
  s.com_acceleration = {x(2), y(2)};
  s.stamp += tau;
  s.seq += 1;
  s.step_elapsed += tau;
  // The support foot lasts what the plan says (a robot holding still keeps it).
  if (!plan.footsteps.empty()) s.support.duration = plan.footsteps.front().duration;
  if (s.step_elapsed >= s.support.duration - 1e-9) {
    if (plan.footsteps.size() > 1) s.support = plan.footsteps[1];
    s.step_elapsed = 0.0;
  }
}

/// A crowd of `m` people walking against the robot (sections 8.2, 8.3):
/// uniform over x in [2, 12], y in [-4, 4]; v_x given, v_y ~ N(0, sigma)
/// (Box-Muller, so the same seed gives the same crowd on every platform).
inline std::vector<Person> walking_crowd(int m, double vx, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uni = [&] { return (rng() >> 11) * (1.0 / 9007199254740992.0); };
  std::vector<Person> out;
  for (int k = 0; k < m; ++k) {
    Person p;
    p.id = static_cast<std::uint32_t>(k);
    p.position = Vec2(2 + 10 * uni(), -4 + 8 * uni());
    const double u1 = std::max(uni(), 1e-300), u2 = uni();
    p.velocity = Vec2(vx, sigma * std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2));
    p.radius = 0.5;
    out.push_back(p);
  }
  return out;
}

/// Section 8.2's crowd: v_x = -0.5, v_y ~ N(0, 0.2).
inline std::vector<Person> oncoming_crowd(int m, std::uint64_t seed) { return walking_crowd(m, -0.5, 0.2, seed); }

/// The planner perceives `people` (observation `seq`, at `stamp`; none:
/// nothing is sent): set_crowd's answer ("" when taken).
inline std::string observe(Planner& planner, const std::vector<Person>& people, std::uint64_t seq, double stamp) {
  if (people.empty()) return {};
  CrowdObservation o;
  o.seq = seq;
  o.stamp = stamp;
  o.people = people;
  return planner.set_crowd(o);
}

/// Runs `steps` periods from `s`; returns every (state, plan) pair.
inline std::vector<LoopRecord> run_loop(Planner& planner, RobotState s, int steps) {
  std::vector<LoopRecord> out;
  out.reserve(steps);
  for (int k = 0; k < steps; ++k) {
    const Plan& p = planner.plan(s);
    out.push_back({s, p});
    advance(s, p, planner.config());
  }
  return out;
}

}  // namespace safewalk::planner::test
