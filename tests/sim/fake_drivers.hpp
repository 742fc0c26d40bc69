// Scripted planning drivers for world tests (no planner): each answers with a
// plan whose samples[0] is the state and whose jerk/footsteps/delay come from
// a function of the state.
#pragma once

#include "safewalk/sim/driver.hpp"
#include "safewalk/sim/plant.hpp"

#include <functional>
#include <optional>
#include <vector>

namespace safewalk::sim::testing {

using planner::Footstep;
using planner::Vec2;

struct Script {
  std::function<Vec2(const planner::RobotState&)> jerk = [](const planner::RobotState&) {
    return Vec2(Vec2::Zero());
  };
  /// Next footstep (none: the robot stays on its foot).
  std::function<std::optional<Footstep>(const planner::RobotState&)> next =
      [](const planner::RobotState&) { return std::optional<Footstep>(); };
  std::function<int(const planner::RobotState&)> collision_delay = [](const planner::RobotState&) {
    return -1;
  };
  std::function<void(planner::Plan&)> tamper = [](planner::Plan&) {};
  bool silent = false;
  int samples = 1;  ///< plan samples: the state, then the jerk held constant (exact integration)
};

class ScriptedDriver final : public PlanDriver {
 public:
  ScriptedDriver() = default;
  explicit ScriptedDriver(Script script) : script_(std::move(script)) {}
  void send_goal(const planner::WalkGoal& goal) override {
    goals.push_back(goal);
    goal_sent_before_state.push_back(states.size());
  }
  void send_crowd(const planner::CrowdObservation& crowd) override { crowds.push_back(crowd); }
  PlanReply request_plan(const planner::RobotState& state) override {
    states.push_back(state);
    PlanReply reply;
    if (script_.silent) return reply;
    plan_ = planner::Plan();
    plan_.state_seq = state.seq;
    plan_.stamp = state.stamp;
    plan_.status = planner::PlanStatus::Walking;
    planner::PlanSample s;
    s.time = state.stamp;
    s.com = state.com;
    s.com_velocity = state.com_velocity;
    s.com_acceleration = state.com_acceleration;
    s.jerk = script_.jerk(state);
    plan_.samples.push_back(s);
    ComState x{state.com, state.com_velocity, state.com_acceleration};
    for (int i = 1; i < script_.samples; ++i) {
      x = integrate_jerk(x, s.jerk, 0.1);
      planner::PlanSample next = s;
      next.time = state.stamp + 0.1 * i;
      next.com = x.position;
      next.com_velocity = x.velocity;
      next.com_acceleration = x.acceleration;
      plan_.samples.push_back(next);
    }
    plan_.footsteps.push_back(state.support);
    if (auto next = script_.next(state)) plan_.footsteps.push_back(*next);
    plan_.collision_delay = script_.collision_delay(state);
    plan_.stats.solve_ms = 0.5;
    script_.tamper(plan_);
    reply.status = PlanReply::Status::Fresh;
    reply.plan = &plan_;
    return reply;
  }
  std::string name() const override { return "scripted"; }

  std::vector<planner::WalkGoal> goals;
  std::vector<std::size_t> goal_sent_before_state;  ///< states requested before each goal
  std::vector<planner::CrowdObservation> crowds;
  std::vector<planner::RobotState> states;

 private:
  Script script_;
  planner::Plan plan_;
};

}  // namespace safewalk::sim::testing
