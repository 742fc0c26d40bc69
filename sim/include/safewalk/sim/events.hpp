// safewalk::sim — the events of a run (the run log's "event" lines): a
// collision, a failure, the rising edge of an alarm, a position goal reached.
// Every event is built by one of EventRecord's named constructors, which set
// exactly the fields its kind carries.
#pragma once

#include "safewalk/planner/types.hpp"
#include "safewalk/sim/constraints.hpp"
#include "safewalk/sim/run_result.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace safewalk::sim {

/// What happened.
enum class EventKind : std::uint8_t {
  Collision,   ///< the robot's and a person's discs overlap
  Failure,     ///< a walking constraint, the map or the planner ended the run
  Alarm,       ///< the followed plan predicts a collision (collision_delay >= 0) after a period without
  GoalReached,  ///< the CoM is within the position goal's tolerance, at rest
  PlannerLost,  ///< no plan for the driver's silence timeout: the robot follows the last plan's continuation
  PlannerBack   ///< a plan answers the state again after PlannerLost: the robot follows it
};
/// "collision", "failure", "alarm", "goal_reached", "planner_lost",
/// "planner_back" (the log's "kind").
const char* to_string(EventKind kind);

/// One event as logged.
struct EventRecord {
  double t = 0.0;
  EventKind kind = EventKind::Failure;
  FailureKind failure = FailureKind::None;///< collision, failure: which one
  std::string detail;                     ///< human-readable: the constraint row and values
  double margin = 0.0;                    ///< failure: the constraint's signed margin (m)
  std::optional<CollisionInfo> collision; ///< collision
  int collision_delay = -1;               ///< alarm: samples
  planner::PlanStatus status = planner::PlanStatus::Walking;  ///< alarm: the plan's status
  Vec2 position = Vec2::Zero();           ///< goal_reached: CoM
  std::optional<double> clearance;        ///< obstacle_contact: distance - obstacle_radius (m)
  std::optional<Vec2> nearest;            ///< obstacle_contact: nearest obstacle point

  /// The first collision, at hit.time; margin = the contact's clearance.
  static EventRecord collided(const CollisionInfo& hit, std::string detail);
  /// A failure of `kind` at `t` (a constraint's margin, 0 when it has none).
  static EventRecord failed(double t, FailureKind kind, std::string detail, double margin = 0.0);
  /// The body cylinder in an obstacle: margin = clearance (< 0), nearest obstacle point.
  static EventRecord obstacle_contact(double t, std::string detail, double clearance, const Vec2& nearest);
  /// An alarm: `collision_delay` samples ahead in a plan of `status`.
  static EventRecord alarm(double t, int collision_delay, planner::PlanStatus status);
  /// The position goal reached with the CoM at `com`.
  static EventRecord goal_reached(double t, const Vec2& com);
  /// The planner lost (`detail`: since when, what the robot follows) or back.
  static EventRecord planner_lost(double t, std::string detail);
  static EventRecord planner_back(double t, std::string detail);
};

}  // namespace safewalk::sim
