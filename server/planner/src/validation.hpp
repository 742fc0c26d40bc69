// Input validation: each function returns "" for good input, else a message
// naming the field and its value (it becomes the plan's message).
#pragma once

#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"

#include <cmath>
#include <sstream>
#include <string>

namespace safewalk::planner {

namespace detail {
constexpr double kMaxPersonRadius = 5.0;   // m: a larger body is not a person
constexpr double kMaxPersonSpeed = 20.0;   // m/s: a faster body is not a person
constexpr double kMaxSpeedFactor = 10.0;   // a CoM faster than this times goal.max_speed_limit is not walking
inline std::string bad_number(const std::string& field, double v) {
  std::ostringstream s;
  s << field << " is not a finite number (" << v << ")";
  return s.str();
}
inline bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
#define SAFEWALK_CHECK_FINITE(field, value)                                   \
  do {                                                                        \
    if (!std::isfinite(value)) return detail::bad_number(field, value);       \
  } while (0)
#define SAFEWALK_CHECK_FINITE2(field, vec)                                    \
  do {                                                                        \
    SAFEWALK_CHECK_FINITE(std::string(field) + ".x", (vec).x());              \
    SAFEWALK_CHECK_FINITE(std::string(field) + ".y", (vec).y());              \
  } while (0)
}  // namespace detail

inline std::string validate_state(const RobotState& s, const PlannerConfig& c) {
  SAFEWALK_CHECK_FINITE("state.stamp", s.stamp);
  SAFEWALK_CHECK_FINITE2("state.com", s.com);
  SAFEWALK_CHECK_FINITE2("state.com_velocity", s.com_velocity);
  SAFEWALK_CHECK_FINITE2("state.com_acceleration", s.com_acceleration);
  SAFEWALK_CHECK_FINITE2("state.support.position", s.support.position);
  SAFEWALK_CHECK_FINITE("state.support.theta", s.support.theta);
  SAFEWALK_CHECK_FINITE("state.step_elapsed", s.step_elapsed);
  SAFEWALK_CHECK_FINITE("state.support.duration", s.support.duration);
  std::ostringstream m;
  const double T = c.mpc.step_duration();
  // The current step may last longer than T (a robot settling or holding
  // still keeps its support foot); what the schedule needs is the time left
  // on this foot: at least one period, at most a step beyond the horizon.
  // With a variable tau (Safe SQP) the bounds are those of tau_min and
  // tau_max (both mpc.tau otherwise).
  const double remaining = s.support.duration - s.step_elapsed;
  const double max_remaining = (T + (c.mpc.horizon_samples + 1) * c.mpc.tau) * (c.mpc.tau_max / c.mpc.tau);
  if (s.step_elapsed < -1e-9 || s.support.duration <= 0.0 || remaining < c.mpc.tau_min - 1e-6 ||
      remaining > max_remaining + 1e-6) {
    m << "state.step_elapsed " << s.step_elapsed << " s with state.support.duration " << s.support.duration
      << " s leaves " << remaining << " s on the support foot, outside [" << c.mpc.tau_min << ", " << max_remaining << "] s";
    return m.str();
  }
  if (s.support.side != Side::Left && s.support.side != Side::Right) return "state.support.side is not a side";
  // The CoM must be near the support foot's kinematic region (7.11b).
  const double ct = std::cos(s.support.theta), st = std::sin(s.support.theta);
  const Vec2 d = s.com - s.support.position;
  const double fx = ct * d.x() + st * d.y(), fy = -st * d.x() + ct * d.y();
  const double L2 = 0.5 * c.robot.stride_L, W = c.robot.stride_W;
  const bool left = s.support.side == Side::Left;
  const double lo = left ? -W : 0.0, hi = left ? 0.0 : W;
  const double out = std::max({std::abs(fx) - L2, lo - fy, fy - hi, 0.0});
  if (out > c.mpc.state_margin) {
    m << "state.com (" << s.com.x() << ", " << s.com.y() << ") is " << out
      << " m outside the kinematic region of the " << to_string(s.support.side) << " support foot at ("
      << s.support.position.x() << ", " << s.support.position.y() << ")";
    return m.str();
  }
  const double speed_limit = detail::kMaxSpeedFactor * c.goal.max_speed_limit;
  if (s.com_velocity.norm() > speed_limit) {
    m << "state.com_velocity |" << s.com_velocity.norm() << "| m/s is beyond any walking speed";
    return m.str();
  }
  return {};
}

inline std::string validate_goal(const WalkGoal& g, const PlannerConfig& c) {
  std::ostringstream m;
  if (g.mode != GoalMode::Velocity && g.mode != GoalMode::Position && g.mode != GoalMode::Stop)
    return "goal.mode is not a goal mode";
  SAFEWALK_CHECK_FINITE2("goal.velocity", g.velocity);
  SAFEWALK_CHECK_FINITE2("goal.position", g.position);
  SAFEWALK_CHECK_FINITE("goal.max_speed", g.max_speed);
  if (g.mode == GoalMode::Velocity && g.velocity.norm() > c.goal.max_speed_limit) {
    m << "goal.velocity |" << g.velocity.norm() << "| m/s exceeds the robot's limit " << c.goal.max_speed_limit
      << " m/s (impossible goal)";
    return m.str();
  }
  if (g.mode == GoalMode::Position) {
    if (g.max_speed > c.goal.max_speed_limit) {
      m << "goal.max_speed " << g.max_speed << " m/s exceeds the robot's limit " << c.goal.max_speed_limit
        << " m/s (impossible goal)";
      return m.str();
    }
    if (g.position.norm() > c.goal.max_goal_distance) {
      m << "goal.position (" << g.position.x() << ", " << g.position.y() << ") is farther than "
        << c.goal.max_goal_distance << " m from the origin (impossible goal)";
      return m.str();
    }
  }
  return {};
}

inline std::string validate_crowd(const CrowdObservation& o, const PlannerConfig& c) {
  std::ostringstream m;
  SAFEWALK_CHECK_FINITE("crowd.stamp", o.stamp);
  SAFEWALK_CHECK_FINITE("crowd.position_uncertainty", o.position_uncertainty);
  SAFEWALK_CHECK_FINITE("crowd.velocity_uncertainty", o.velocity_uncertainty);
  if (static_cast<long>(o.people.size()) > c.crowd.max_people) {
    m << "crowd.people has " << o.people.size() << " people, more than crowd.max_people = " << c.crowd.max_people;
    return m.str();
  }
  for (std::size_t k = 0; k < o.people.size(); ++k) {
    const Person& p = o.people[k];
    const std::string f = "crowd.people[" + std::to_string(k) + "]";
    SAFEWALK_CHECK_FINITE2(f + ".position", p.position);
    SAFEWALK_CHECK_FINITE2(f + ".velocity", p.velocity);
    SAFEWALK_CHECK_FINITE(f + ".radius", p.radius);
    if (p.radius < 0.0) {
      m << f << ".radius is negative (" << p.radius << ")";
      return m.str();
    }
    if (p.radius > detail::kMaxPersonRadius) {
      m << f << ".radius " << p.radius << " m is not a person";
      return m.str();
    }
    if (p.velocity.norm() > detail::kMaxPersonSpeed) {
      m << f << ".velocity |" << p.velocity.norm() << "| m/s is not a person's";
      return m.str();
    }
  }
  return {};
}

#undef SAFEWALK_CHECK_FINITE
#undef SAFEWALK_CHECK_FINITE2

}  // namespace safewalk::planner
