// safewalk::client — plan accessors and the next state's support fields
// (robot.hpp). The step-end rule is the planner's advance_support
// (safewalk/planner/step_end.hpp), the one the simulator's plant applies,
// with the duration the plan gives the support foot; tests/dds/
// test_client_robot.cpp checks it against whole simulated walks.
#include "safewalk/client/robot.hpp"

#include "safewalk/client/convert.hpp"
#include "safewalk/planner/step_end.hpp"

#include <cmath>

namespace safewalk::client {

namespace {

constexpr double kFootMatch = 1e-6;        // m, rad: "this footstep is the support foot"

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
  const int f = find_footstep(footsteps, support);
  if (f < 0) {
    next.step_elapsed = step_elapsed + dt;
    next.foot.duration = support.duration + dt;
    next.event = FootEvent::Held;
    return next;
  }
  const auto index = static_cast<std::size_t>(f);
  next.foot.duration = footsteps[index].duration;  // extended when the robot settles or stands
  next.step_elapsed = step_elapsed;
  const planner::Footstep* following = index + 1 < footsteps.size() ? &footsteps[index + 1] : nullptr;
  switch (planner::advance_support(next.foot, next.step_elapsed, dt, stamp + dt, following)) {
    case planner::StepEnd::Kept: next.event = FootEvent::Kept; break;
    case planner::StepEnd::Switched: next.event = FootEvent::Switched; break;
    case planner::StepEnd::Overrun: next.event = FootEvent::Overrun; break;
  }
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
