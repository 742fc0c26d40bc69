// safewalk::client — plan accessors and the next state's support fields
// (robot.hpp). The foot rules are the simulator's (sim::RobotPlant::advance
// with the duration the plan gives the support foot); tests/dds/
// test_client_robot.cpp checks them against whole simulated walks.
#include "safewalk/client/robot.hpp"

#include "safewalk/client/convert.hpp"

#include <cmath>

namespace safewalk::client {

namespace {

constexpr double kFootMatch = 1e-6;        // m, rad: "this footstep is the support foot"
constexpr double kStepEndTolerance = 1e-6; // s: eight periods of 0.1 s end a 0.8 s step

}  // namespace

bool has_samples(const safewalk::WalkPlan& plan) { return !plan.samples().empty(); }

const safewalk::PlanSample* first_sample(const safewalk::WalkPlan& plan) {
  return plan.samples().empty() ? nullptr : &plan.samples().front();
}

int find_footstep(const std::vector<planner::Footstep>& footsteps, const planner::Footstep& support) {
  for (std::size_t f = 0; f < footsteps.size(); ++f) {
    const planner::Footstep& s = footsteps[f];
    if (s.side == support.side && (s.position - support.position).norm() <= kFootMatch &&
        std::abs(s.theta - support.theta) <= kFootMatch)
      return static_cast<int>(f);
  }
  return -1;
}

Support next_support(const planner::Footstep& support, double step_elapsed, double stamp,
                     const std::vector<planner::Footstep>& footsteps, double dt) {
  Support next;
  next.foot = support;
  next.step_elapsed = step_elapsed + dt;
  const int f = find_footstep(footsteps, support);
  if (f < 0) {
    next.foot.duration = support.duration + dt;
    next.event = FootEvent::Held;
    return next;
  }
  const auto index = static_cast<std::size_t>(f);
  next.foot.duration = footsteps[index].duration;  // extended when the robot settles or stands
  if (next.step_elapsed + kStepEndTolerance < next.foot.duration) {
    next.event = FootEvent::Kept;
    return next;
  }
  if (index + 1 >= footsteps.size()) {
    next.foot.duration = next.step_elapsed + dt;  // held for one more period
    next.event = FootEvent::Overrun;
    return next;
  }
  // The step ended `overshoot` seconds ago (0 when durations are multiples of dt).
  double overshoot = next.step_elapsed - next.foot.duration;
  if (overshoot < kStepEndTolerance) overshoot = 0.0;
  next.foot = footsteps[index + 1];
  next.foot.start_time = stamp + dt - overshoot;
  next.step_elapsed = overshoot;
  next.event = FootEvent::Switched;
  return next;
}

Support next_support(const safewalk::RobotState& answered, const safewalk::WalkPlan& plan, double dt) {
  const planner::RobotState state = from_wire(answered);
  return next_support(state.support, state.step_elapsed, state.stamp, from_wire(plan).footsteps, dt);
}

safewalk::RobotState next_state(const safewalk::RobotState& answered, const safewalk::WalkPlan& plan, double dt,
                                const safewalk::Vec2& com, const safewalk::Vec2& com_velocity,
                                const safewalk::Vec2& com_acceleration) {
  const Support support = next_support(answered, plan, dt);
  planner::RobotState next;
  next.seq = answered.seq() + 1;
  next.stamp = answered.stamp() + dt;
  next.com = {com.x(), com.y()};
  next.com_velocity = {com_velocity.x(), com_velocity.y()};
  next.com_acceleration = {com_acceleration.x(), com_acceleration.y()};
  next.support = support.foot;
  next.step_elapsed = support.step_elapsed;
  return to_wire(next, answered.robot_id());
}

}  // namespace safewalk::client
