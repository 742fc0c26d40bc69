// safewalk::sim — the planner called directly (no DDS): the batch evaluator's
// driver.
#pragma once

#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/driver.hpp"

namespace safewalk::sim {

class InProcessDriver final : public PlanDriver {
 public:
  /// Uses `planner` (not owned; must outlive the driver).
  explicit InProcessDriver(planner::Planner& planner) : planner_(planner) {}
  /// A refused goal or crowd is reported by the next plan (PLAN_INVALID_INPUT).
  void send_goal(const planner::WalkGoal& goal) override;
  void send_crowd(const planner::CrowdObservation& crowd) override;
  /// Always Fresh; wait_ms is the wall time of plan().
  PlanReply request_plan(const planner::RobotState& state) override;
  std::string name() const override { return "in_process"; }

 private:
  planner::Planner& planner_;
};

}  // namespace safewalk::sim
