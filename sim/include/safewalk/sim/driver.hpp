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
  std::string message;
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
