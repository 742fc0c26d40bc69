#include "safewalk/sim/driver.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::sim {

namespace {

constexpr double kRest = 1e-3;  // m/s, m/s^2: a last sample this still is at rest

bool ends_at_rest(const planner::Plan& plan) {
  return !plan.samples.empty() && plan.samples.back().com_velocity.norm() <= kRest &&
         plan.samples.back().com_acceleration.norm() <= kRest;
}

}  // namespace

void LastPlan::keep(const planner::Plan& plan) {
  main_ = plan;
  has_ = true;
  stop_.samples.clear();
  stop_.footsteps.clear();
  if (plan.stop_samples.empty() || plan.samples.size() < 2) return;
  stop_ = plan;  // strategy, tau, clearance, statistics, the goal's fate
  stop_.state_seq = plan.state_seq + 1;
  stop_.stamp = plan.stop_samples.front().time;
  stop_.status = planner::PlanStatus::Stopping;
  stop_.message = "the stopping continuation of the plan for state " + std::to_string(plan.state_seq);
  stop_.collision_delay = -1;
  stop_.collision_velocity_robot = stop_.collision_velocity_person = 0.0;
  stop_.samples.swap(stop_.stop_samples);
  stop_.footsteps.swap(stop_.stop_footsteps);
  stop_.stop_samples.clear();
  stop_.stop_footsteps.clear();
}

PlanReply LastPlan::follow(double t) const {
  PlanReply reply;
  reply.status = PlanReply::Status::Stale;
  if (!has_) return reply;
  const planner::Plan& plan = has_continuation() ? stop_ : main_;
  reply.plan = &plan;
  // The sample of the period starting at t: periods of the followed plan's
  // own tau since its first sample.
  const double periods = (t - plan.stamp) / plan.tau;
  const std::uint64_t ahead = periods > 0.0 ? static_cast<std::uint64_t>(std::llround(periods)) : 0;
  const std::uint64_t last = plan.samples.empty() ? 0 : plan.samples.size() - 1;
  // Past the end the robot stands, when the plan leaves it at rest (a
  // continuation always does); a plan that ends moving has no sample there.
  const bool stands = &plan == &stop_ || ends_at_rest(plan);
  reply.sample_index = static_cast<int>(stands ? std::min(ahead, last) : ahead);
  reply.standing = stands && ahead > last;
  reply.message = std::string(has_continuation() ? "following the stopping continuation of" : "following") +
                  " the plan for state " + std::to_string(main_.state_seq) +
                  (ahead > last ? " (ended: standing)" : "");
  return reply;
}

}  // namespace safewalk::sim
