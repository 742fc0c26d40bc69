// safewalk::sim — what one run of the world produced: its outcome, the first
// failure, alarms, counts of states and plans, and the figures of section 8.2.
// One serializer (result_json in the library's sources) writes it for the run
// log's summary line and the evaluator's rows.
#pragma once

#include "safewalk/sim/constraints.hpp"
#include "safewalk/sim/perception.hpp"
#include "safewalk/sim/plant.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace safewalk::sim {

/// The first collision of a run.
struct CollisionInfo {
  std::uint32_t person_id = 0;
  double time = 0.0;
  Contact contact;
};

/// Everything a run produced, for the summary and the evaluator.
struct RunResult {
  enum class Outcome : std::uint8_t { Completed, Collision, Failure };
  Outcome outcome = Outcome::Completed;
  FailureKind failure = FailureKind::None;  ///< the first failure (Collision too)
  std::string failure_detail;
  double failure_time = -1.0;               ///< s, -1 when none
  double end_time = 0.0;                    ///< time of the last state (s)
  double first_alarm_time = -1.0;           ///< s, -1 when no alarm
  int alarms = 0;                           ///< rising edges of collision_delay >= 0
  std::optional<CollisionInfo> collision;
  double goal_reached_time = -1.0;          ///< s, -1 when not (position goals only)
  /// m: smallest measured clearance of the body cylinder to the map's
  /// obstacles over the logged states (distance - obstacle_radius);
  /// nullopt without a map or when nothing was ever within obstacle_range.
  std::optional<double> min_obstacle_clearance;
  std::uint64_t states_sent = 0;
  std::uint64_t plans_received = 0;         ///< fresh plans answering their state
  std::uint64_t plans_stale = 0;            ///< periods that followed an older plan (late or solver failure)
  int planner_lost = 0;                     ///< planner_lost events (realtime DDS: no plan for the silence timeout)
  std::uint64_t period_overruns = 0;        ///< realtime: periods that started more than tau late
  double max_period_lateness_ms = 0.0;      ///< realtime: the latest start of a period after its schedule
  std::vector<double> solve_ms;             ///< plan.stats.solve_ms of every fresh plan
  std::vector<double> wait_ms;              ///< request-to-answer wall time of every fresh plan
  /// The solver's largest work over the fresh plans (the plans' SolveStats,
  /// in process or through DDS alike).
  std::uint32_t solves_max = 0;             ///< most solves in one period
  std::uint32_t iterations_max = 0;         ///< most iterations of one solve
  std::uint32_t changes_max = 0;            ///< most active-set changes of one solve
  std::uint32_t period_iterations_max = 0;  ///< most iterations of one period (its solves summed)
  std::uint32_t period_changes_max = 0;     ///< most active-set changes of one period (summed)
  // The nonlinear MPC over the fresh plans (their planner::SqpStats) and the
  // periods' lengths (the followed plans' tau).
  std::uint32_t sqp_iterations_max = 0;     ///< most Newton iterations of one plan
  std::int32_t sqp_first_feasible_max = -1; ///< latest first feasible iteration of a plan (-1: none had one)
  std::uint64_t sqp_relaxed = 0;            ///< fresh plans whose accepted iterate was relaxed
  std::optional<double> sqp_factorizations_p50;  ///< median factorizations per fresh plan
  std::optional<double> plan_tau_min;       ///< s, the shortest period (followed plan's tau)
  std::optional<double> plan_tau_max;       ///< s, the longest period
  double distance = 0.0;                    ///< CoM path length (m)
  std::optional<double> mean_speed_after_3s;///< |c(T) - c(3)| / (T - 3) (m/s), T > 3 s
  std::optional<double> mean_forward_speed_after_3s;  ///< (c_x(T) - c_x(3)) / (T - 3)
  // Progress and comfort (sim/src/progress_metrics.hpp; docs/results.md, metrics).
  /// m: signed distance covered along the reference, sum over periods of
  /// (c(t_k+1) - c(t_k)) . u_k, u_k the unit reference of the goal in force
  /// (velocity goal: its direction; position goal: towards the goal);
  /// nullopt when no goal with a direction was ever in force.
  std::optional<double> progress;
  bool position_goal = false;               ///< a position goal was in force at some time
  /// m: smallest clearance to any person over the logged states,
  /// |c - m| - (D_robot + D_person) (< 0: a collision); nullopt without people.
  std::optional<double> min_person_clearance;
  double comfort_time = 0.0;                ///< s with a person's centre closer than d_ref to the CoM
  double jerk_squared_integral = 0.0;       ///< sum over periods of |j|^2 tau (m^2/s^5)
  ComState final_com;
  Footstep final_support;
  bool capture_point_in_support = false;    ///< xi(T) in the support foot (7.11a rectangle)

  /// What the sensor did and how well D_p + D_v t covered its errors (perception.hpp).
  PerceptionStats perception;

  /// anticipation time = failure_time - first_alarm_time (0 when the failure
  /// was not anticipated); nullopt when the run did not fail.
  std::optional<double> anticipation_time() const;
  bool failed() const { return outcome != Outcome::Completed; }
  /// A run that did not fail but raised alarms (section 8.2's false alarms).
  bool false_alarm() const { return !failed() && alarms > 0; }
  /// A position goal was in force and reached (goal_reached_time >= 0).
  bool goal_reached() const { return position_goal && goal_reached_time >= 0.0; }
};
const char* to_string(RunResult::Outcome outcome);  ///< "completed", "collision", "failure"

}  // namespace safewalk::sim
