#include "safewalk/sim/in_process_driver.hpp"

#include <chrono>

namespace safewalk::sim {

void InProcessDriver::send_goal(const planner::WalkGoal& goal) { (void)planner_.set_goal(goal); }

void InProcessDriver::send_crowd(const planner::CrowdObservation& crowd) {
  (void)planner_.set_crowd(crowd);
}

PlanReply InProcessDriver::request_plan(const planner::RobotState& state) {
  const auto start = std::chrono::steady_clock::now();
  const planner::Plan& plan = planner_.plan(state);  // valid until the next call
  PlanReply reply;
  reply.status = PlanReply::Status::Fresh;
  reply.plan = &plan;
  reply.wait_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return reply;
}

}  // namespace safewalk::sim
