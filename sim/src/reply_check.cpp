#include "reply_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace safewalk::sim {

namespace {

constexpr double kFootMatch = 1e-6;            // m, rad: "this footstep is the support foot"
constexpr std::size_t kSeqMessageChars = 160;  // room for a message with two sequence numbers

std::string format_seq(const char* fmt, unsigned long long a, unsigned long long b) {
  char buf[kSeqMessageChars];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

}  // namespace

bool same_foot(const Footstep& a, const Footstep& b) {
  return a.side == b.side && (a.position - b.position).norm() <= kFootMatch &&
         std::abs(a.theta - b.theta) <= kFootMatch;
}

int find_support(const planner::Plan& plan, const Footstep& support) {
  for (std::size_t f = 0; f < plan.footsteps.size(); ++f)
    if (same_foot(plan.footsteps[f], support)) return static_cast<int>(f);
  return -1;
}

Verdict validate_reply(const PlanReply& reply, const planner::RobotState& state,
                       const ComState& x, double match_tolerance) {
  using Status = PlanReply::Status;
  if (reply.status == Status::Silent || reply.status == Status::Error || reply.plan == nullptr)
    return {FailureKind::PlannerSilent,
            "no plan for state " + std::to_string(state.seq) +
                (reply.message.empty() ? "" : ": " + reply.message)};
  const planner::Plan& plan = *reply.plan;
  const auto k = static_cast<unsigned long long>(state.seq);
  if (reply.status == Status::Fresh && plan.state_seq != state.seq)
    return {FailureKind::InvalidPlan,
            format_seq("the plan answers state %llu, not state %llu",
                       static_cast<unsigned long long>(plan.state_seq), k)};
  if (plan.status == planner::PlanStatus::InvalidInput)
    return {FailureKind::InvalidPlan, "the planner refused the input: " + plan.message};
  if (reply.sample_index < 0 || static_cast<std::size_t>(reply.sample_index) >= plan.samples.size())
    return {FailureKind::InvalidPlan,
            format_seq("the plan has %llu samples, sample %llu is needed",
                       static_cast<unsigned long long>(plan.samples.size()),
                       static_cast<unsigned long long>(reply.sample_index)) +
                " (status " + planner::to_string(plan.status) + ")"};
  if (!(std::isfinite(plan.tau) && plan.tau > 0.0))
    return {FailureKind::InvalidPlan, "the plan's tau (" + std::to_string(plan.tau) + " s) is not a positive duration"};
  const planner::PlanSample& sample = plan.samples[static_cast<std::size_t>(reply.sample_index)];
  if (!sample.jerk.allFinite()) return {FailureKind::InvalidPlan, "the plan's jerk is not finite"};
  if (reply.status == Status::Fresh) {
    const double mismatch = std::max({(sample.com - x.position).norm(),
                                      (sample.com_velocity - x.velocity).norm(),
                                      (sample.com_acceleration - x.acceleration).norm()});
    if (!(mismatch <= match_tolerance))
      return {FailureKind::InvalidPlan, "samples[0] is not the state answered (differs by " +
                                            std::to_string(mismatch) + ")"};
    if (plan.footsteps.empty() || !same_foot(plan.footsteps[0], state.support))
      return {FailureKind::InvalidPlan, "footsteps[0] is not the support foot"};
  } else if (find_support(plan, state.support) < 0) {
    return {FailureKind::InvalidPlan, "the last plan does not contain the support foot"};
  }
  return {};
}

}  // namespace safewalk::sim
