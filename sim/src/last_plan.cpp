#include "safewalk/sim/driver.hpp"

#include <algorithm>

namespace safewalk::sim {

void LastPlan::keep(const planner::Plan& plan) {
  main_ = plan;
  has_ = true;
  stop_.samples.clear();
  stop_.footsteps.clear();
  if (plan.stop_samples.empty() || plan.samples.size() < 2) return;
  stop_.state_seq = plan.state_seq + 1;
  stop_.stamp = plan.stop_samples.front().time;
  stop_.status = planner::PlanStatus::Stopping;
  stop_.message = "the stopping continuation of the plan for state " + std::to_string(plan.state_seq);
  stop_.collision_delay = -1;
  stop_.collision_velocity_robot = stop_.collision_velocity_person = 0.0;
  stop_.strategy = plan.strategy;
  stop_.tau = plan.tau;
  stop_.obstacle_clearance = plan.obstacle_clearance;
  stop_.samples = plan.stop_samples;
  stop_.footsteps = plan.stop_footsteps;
  stop_.stats = plan.stats;
  stop_.goal_seq = plan.goal_seq;
  stop_.goal_fate = plan.goal_fate;
  stop_.goal_message = plan.goal_message;
}

PlanReply LastPlan::follow(std::uint64_t seq) const {
  PlanReply reply;
  reply.status = PlanReply::Status::Stale;
  if (!has_) return reply;
  const planner::Plan& plan = has_continuation() ? stop_ : main_;
  reply.plan = &plan;
  const std::uint64_t ahead = seq > plan.state_seq ? seq - plan.state_seq : 0;
  const std::uint64_t last = plan.samples.empty() ? 0 : plan.samples.size() - 1;
  reply.sample_index = static_cast<int>(std::min(ahead, last));
  reply.message = std::string(has_continuation() ? "following the stopping continuation of" : "following") +
                  " the plan for state " + std::to_string(main_.state_seq) +
                  (ahead > last ? " (ended: standing)" : "");
  return reply;
}

}  // namespace safewalk::sim
