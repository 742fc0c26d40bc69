// safewalk::sim — how the world asks for plans. One interface, two drivers:
// in process (InProcessDriver: a safewalk::planner::Planner) for the batch
// evaluator, and over DDS (safewalk-sim) for the simulator.
#pragma once

#include "safewalk/planner/types.hpp"

#include <cstdint>
#include <string>

namespace safewalk::sim {

/// The answer to one request.
struct PlanReply {
  enum class Status : std::uint8_t {
    Fresh,   ///< `plan` answers the state: apply its sample 0
    Stale,   ///< no answer in time (realtime mode): follow the last plan's sample `sample_index`
    Silent,  ///< no plan at all within the timeout
    Error    ///< the driver failed (message says why)
  };
  Status status = Status::Silent;
  /// Valid until the next call on the driver; nullptr when Silent/Error.
  const planner::Plan* plan = nullptr;
  int sample_index = 0;      ///< sample of `plan` whose jerk applies now
  double wait_ms = 0.0;      ///< wall time from the request to the answer
  /// No plan for the driver's silence timeout (realtime DDS): the planner is
  /// lost, the robot follows the last plan's continuation to rest.
  bool planner_lost = false;
  /// Past the end of a plan that ends at rest (LastPlan): the robot stands
  /// on its support foot, kept for another step from now (as the planner's
  /// hold plan does), whatever the plan's footstep said.
  bool standing = false;
  /// Realtime: how late this period's request started after its schedule
  /// (T0 + the state's stamp), ms; 0 in lockstep and in process.
  double lateness_ms = 0.0;
  std::string message;
};

/// The last plan a robot received and what it follows from it while no
/// newer plan answers its states: the plan's stopping continuation
/// (planner::Plan::stop_samples, a plan to rest from samples[1]) from the
/// first period without an answer, or, when the plan has none (it ends at
/// rest itself), the plan's own samples. Past their last sample the robot
/// stands (the last sample, its jerk zero, and the last footstep, kept) when
/// that sample is at rest; a plan that ends moving has no sample there.
class LastPlan {
 public:
  /// Keeps a copy of `plan` (answering state plan.state_seq) and builds its continuation.
  void keep(const planner::Plan& plan);
  void forget() { has_ = false; }
  bool has() const { return has_; }
  /// The plan kept (valid while has()).
  const planner::Plan& main() const { return main_; }
  /// Whether the plan kept has a stopping continuation.
  bool has_continuation() const { return has_ && !stop_.samples.empty(); }
  /// The Stale reply for the period starting at time `t` (after
  /// main().stamp): the plan followed (the continuation as a plan of its
  /// own: state_seq + 1, its samples from samples[1]'s time, status
  /// PLAN_STOPPING, no collision report) and its sample for that period,
  /// (t - stamp) / tau of that plan (rounded; clamped to the last when it is
  /// at rest). Valid until the next keep().
  PlanReply follow(double t) const;

 private:
  planner::Plan main_;
  planner::Plan stop_;
  bool has_ = false;
};

/// A planning service as seen from the robot.
class PlanDriver {
 public:
  virtual ~PlanDriver() = default;
  /// Publishes a new goal (the latest one counts).
  virtual void send_goal(const planner::WalkGoal& goal) = 0;
  /// Publishes what perception sees now (sent before the state of the same period).
  virtual void send_crowd(const planner::CrowdObservation& crowd) = 0;
  /// Publishes the state and waits for the plan answering it.
  virtual PlanReply request_plan(const planner::RobotState& state) = 0;
  /// Names the driver in the log header ("in_process", "dds", ...).
  virtual std::string name() const = 0;
};

}  // namespace safewalk::sim
