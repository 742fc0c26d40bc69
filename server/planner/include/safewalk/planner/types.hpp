// safewalk::planner — plain C++ mirrors of the wire types (idl/safewalk.idl).
//
// The planner knows no DDS: the service converts these to and from the
// generated types, the batch evaluator uses them directly. Field names and
// meanings are those of the IDL. Units SI, world frame, xy plane.
// Header-only, so that DDS clients can use it without linking the planner.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace safewalk::planner {

using Vec2 = Eigen::Vector2d;

/// Plan::obstacle_clearance when no static obstacle is within the query
/// range of any sample (or there is no map), m. Equal to
/// obstacles::kNoObstacleClearance; compare with a fraction of it (e.g.
/// clearance >= 0.5 * kNoObstacleClearance), not with equality.
constexpr double kNoObstacleClearance = 1e9;

enum class Side : std::uint8_t { Left, Right };
inline const char* to_string(Side side) { return side == Side::Left ? "left" : "right"; }
inline Side other(Side s) { return s == Side::Left ? Side::Right : Side::Left; }

/// A foot on the ground: centre, yaw, which foot; on the ground from
/// start_time for duration seconds.
struct Footstep {
  Vec2 position = Vec2::Zero();
  double theta = 0.0;
  Side side = Side::Left;
  double start_time = 0.0;
  double duration = 0.8;
};

struct Person {
  std::uint32_t id = 0;
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  double radius = 0.5;
};

/// Everybody perceived at `stamp`. A negative uncertainty means "not given":
/// the planner's configured D_p / D_v are used (7.37).
struct CrowdObservation {
  std::uint64_t seq = 0;
  double stamp = 0.0;
  double position_uncertainty = -1.0;  ///< D_p, m
  double velocity_uncertainty = -1.0;  ///< D_v, m/s
  std::vector<Person> people;
};

enum class GoalMode : std::uint8_t { Velocity, Position, Stop };
inline const char* to_string(GoalMode mode) {
  switch (mode) {
    case GoalMode::Velocity: return "GOAL_VELOCITY";
    case GoalMode::Position: return "GOAL_POSITION";
    case GoalMode::Stop: return "GOAL_STOP";
  }
  return "GOAL_UNKNOWN";
}

struct WalkGoal {
  std::uint64_t seq = 0;
  GoalMode mode = GoalMode::Velocity;
  Vec2 velocity = Vec2::Zero();  ///< GOAL_VELOCITY: reference CoM velocity
  Vec2 position = Vec2::Zero();  ///< GOAL_POSITION: where to stop
  double max_speed = 0.0;        ///< GOAL_POSITION: speed cap (<= 0: configured default)
};

struct RobotState {
  std::uint64_t seq = 0;
  double stamp = 0.0;
  Vec2 com = Vec2::Zero();
  Vec2 com_velocity = Vec2::Zero();
  Vec2 com_acceleration = Vec2::Zero();
  Footstep support;
  double step_elapsed = 0.0;  ///< time since `support` touched down, s
};

enum class PlanStatus : std::uint8_t {
  Walking,
  Stopping,
  EmergencyStop,
  CollisionMitigation,
  InvalidInput,
  NoGoal,
  SolverFailure,
  GoalReached
};
inline const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::Walking: return "PLAN_WALKING";
    case PlanStatus::Stopping: return "PLAN_STOPPING";
    case PlanStatus::EmergencyStop: return "PLAN_EMERGENCY_STOP";
    case PlanStatus::CollisionMitigation: return "PLAN_COLLISION_MITIGATION";
    case PlanStatus::InvalidInput: return "PLAN_INVALID_INPUT";
    case PlanStatus::NoGoal: return "PLAN_NO_GOAL";
    case PlanStatus::SolverFailure: return "PLAN_SOLVER_FAILURE";
    case PlanStatus::GoalReached: return "PLAN_GOAL_REACHED";
  }
  return "PLAN_UNKNOWN";
}

struct PlanSample {
  double time = 0.0;
  Vec2 com = Vec2::Zero();
  Vec2 com_velocity = Vec2::Zero();
  Vec2 com_acceleration = Vec2::Zero();
  Vec2 cop = Vec2::Zero();
  Vec2 jerk = Vec2::Zero();  ///< applied over [time, time + tau]
};

/// The solver's work for one plan. iterations and active_set_changes add
/// up every solve of the period (the deferrable stop's shorter horizons, the
/// alarm's diagnosis, a stopping plan); the *_max fields are those of its
/// largest single solve, which the solver.max_iterations and
/// solver.max_active_set_changes limits bound. The wire's SolveStats
/// (idl/safewalk.idl) carries every field.
struct SolveStats {
  double solve_ms = 0.0;
  std::uint32_t iterations = 0;
  std::uint32_t active_set_changes = 0;
  std::uint32_t levels = 0;
  std::uint32_t solves = 0;                  ///< solver calls this period
  std::uint32_t iterations_max = 0;          ///< most iterations of one solve
  std::uint32_t active_set_changes_max = 0;  ///< most active-set changes of one solve
  /// Rows whose state in a solve's warm-start guess differs from its
  /// answer's, summed over the solves (the lower bound of the active-set
  /// changes, thesis section 8.3.3; free rows not counted). Not on the wire.
  std::uint32_t guess_wrong_rows = 0;
  /// Fixed-timing solves (the strategy's, the stopping continuations') that
  /// started from a periodic guess (8.2)-(8.3), and those of them whose
  /// guess the solver certified as the answer (every level, no active-set
  /// iteration). Not on the wire.
  std::uint32_t periodic_guesses = 0;
  std::uint32_t periodic_certified = 0;
};

/// How a plan's nonlinear MPC (variable step duration and rotation) was
/// solved: the sequential quadratic programming of docs/safe_sqp.md. With
/// both step intervals zero the problem is the fixed-timing one, solved once
/// (method "fixed", one Newton iteration). The wire's SqpStats carries every
/// field.
struct SqpStats {
  std::string method = "fixed";              ///< "fixed" | "safe" | "line_search"
  std::uint32_t newton_iterations = 0;       ///< QPs solved for this plan's main problem
  std::int32_t first_feasible_iteration = -1; ///< 1-based Newton iteration whose iterate meets the
                                              ///< nonlinear constraints to sqp.tolerance; -1: none
  bool relaxed = false;                      ///< the accepted iterate violates a hard row (6.43)
  std::uint32_t factorizations = 0;          ///< active-set changes summed over the QPs
  std::uint32_t factorization_lower_bound = 0; ///< rows whose activity differs between the guess and the answer
  std::string termination;                   ///< "feasible" | "step" | "max_iterations" | "fixed" |
                                              ///< "budget" (sqp.period_changes) | "no_progress"
                                              ///< (the last resort after a rejected iterate that
                                              ///< did not lower the violation, itself infeasible)
  double qp_ms = 0.0;                        ///< CPU in the QP solves, ms (an indication)
  double total_ms = 0.0;                     ///< CPU of the whole SQP, ms (an indication)
};

/// What became of the latest goal given to the planner.
enum class GoalFate : std::uint8_t { None, Accepted, Refused };
inline const char* to_string(GoalFate fate) {
  switch (fate) {
    case GoalFate::None: return "GOAL_NONE";
    case GoalFate::Accepted: return "GOAL_ACCEPTED";
    case GoalFate::Refused: return "GOAL_REFUSED";
  }
  return "GOAL_UNKNOWN";
}

/// The plan answering one RobotState; same shape as the wire's WalkPlan.
struct Plan {
  std::uint64_t state_seq = 0;
  double stamp = 0.0;
  PlanStatus status = PlanStatus::NoGoal;
  std::string message;
  std::int32_t collision_delay = -1;       ///< samples; -1: no collision predicted
  double collision_velocity_robot = 0.0;   ///< n . c_dot at the predicted collision
  double collision_velocity_person = 0.0;  ///< -n . m_dot at the predicted collision
  std::string strategy;
  double tau = 0.1;
  double obstacle_clearance = kNoObstacleClearance;  ///< m; kNoObstacleClearance when no obstacle in range
  std::vector<PlanSample> samples;         ///< samples[0] = the state answered
  std::vector<Footstep> footsteps;         ///< footsteps[0] = the current support foot
  SolveStats stats;
  SqpStats sqp;                            ///< the nonlinear MPC's iterations (see SqpStats)
  std::uint64_t goal_seq = 0;              ///< seq of the latest goal received (0: none)
  GoalFate goal_fate = GoalFate::None;     ///< its fate, until the next goal
  std::string goal_message;                ///< why it was refused
  /// The stopping continuation (the backup plan): a plan to rest that starts
  /// at samples[1] (stop_samples[0] is samples[1]'s state and time) and
  /// ends at rest with the capture point in its last footstep, checked
  /// against the robot's constraints and the map; the robot follows it when
  /// no plan answers its next state. Empty when the plan itself ends at rest
  /// (follow it to its end, then stand), or when no stop could be verified
  /// (the message says so).
  std::vector<PlanSample> stop_samples;
  std::vector<Footstep> stop_footsteps;    ///< stop_footsteps[0] = the foot on the ground at samples[1]
};

}  // namespace safewalk::planner
