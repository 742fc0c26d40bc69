// safewalk::sim (private) — one run of a World: the state that lasts from
// period to period (plant, people, the last plan followed, alarms, the
// result) and the three phases of a control period (world.hpp):
//   observe   the state at t: collisions, the map, (7.11a-c), the goal;
//   exchange  crowd and state to the planner, its reply validated, the
//             previous plan followed on PLAN_SOLVER_FAILURE, the map check;
//   apply     the alarm, the log line, the jerk for the followed plan's tau,
//             the foot switch, the people moved, the clock advanced by that tau.
#pragma once

#include "safewalk/obstacles/obstacle_query.hpp"
#include "safewalk/sim/crowd_models.hpp"
#include "safewalk/sim/events.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include "period_clock.hpp"
#include "progress_metrics.hpp"
#include "reply_check.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace safewalk::sim {

class WorldRun {
 public:
  /// The run of `scenario` (validated by World) against `driver`; `log` may be null.
  WorldRun(const Scenario& scenario, const planner::PlannerConfig& config, const WorldOptions& options,
           const std::shared_ptr<const obstacles::ObstacleMap>& map, PlanDriver& driver, RunLogWriter* log);

  /// The loop of the phases, from the start to the end or the first failure.
  RunResult run();

 private:
  /// What one control period learned, and its log line.
  struct Period {
    std::uint64_t k = 0;                ///< the state's seq
    double t = 0.0;
    ComState x;                         ///< the state at t
    double wall_axis_distance = 0.0;    ///< CoM axis to the map (obstacle_range without one)
    StepRecord record;
    std::vector<EventRecord> events;
  };
  /// The plan the robot follows over [t, t + plan->tau].
  struct Guidance {
    const planner::Plan* plan = nullptr;
    int sample_index = 0;
    Vec2 jerk = Vec2::Zero();
    const Footstep* next = nullptr;     ///< the plan's footstep after the support foot
    bool standing = false;              ///< past the end of a plan at rest: keep the support foot
  };

  // ---- observe and check ----
  void send_due_goals(double t);
  Period observe(std::uint64_t k, double t);
  void check_collision(Period& p);
  std::optional<double> check_obstacles(Period& p, bool had_failure);
  void check_constraints(Period& p);
  void check_goal(Period& p);
  bool ends() const;

  // ---- exchange with the planner ----
  std::optional<Guidance> exchange(Period& p);
  void note_planner(Period& p, const PlanReply& reply);
  planner::RobotState send_crowd_and_state(Period& p);
  Verdict judge(Period& p, const planner::RobotState& state, const PlanReply& reply, Guidance& g);
  Verdict follow_previous_plan(Period& p, const planner::RobotState& state, const PlanReply& reply,
                               Verdict verdict, Guidance& g) const;
  Verdict check_planner_map(const Period& p, const PlanReply& reply, const Guidance& g);
  void count_reply(const PlanReply& reply, const Guidance& g);
  void count_sqp(const planner::SqpStats& sqp);
  void take_plan(Period& p, Guidance& g);

  // ---- apply ----
  void raise_alarm(Period& p, const Guidance& g);
  void log_period(const Period& p) const;
  void apply(const Guidance& g);
  RunResult finish();
  Sensor make_sensor() const;

  /// Adds the event to the period; a failure (collision too) is the run's
  /// failure when it is the first.
  void report(Period& p, EventRecord e);

  const Scenario& scenario_;
  const planner::PlannerConfig& config_;
  const WorldOptions& options_;
  const std::shared_ptr<const obstacles::ObstacleMap>& map_;
  PlanDriver& driver_;
  RunLogWriter* log_;
  const RobotParams& robot_;
  const double omega_;
  const double tol_;
  PeriodClock clock_;  ///< the period's start; periods last the followed plan's tau

  std::vector<Person> people_;
  std::unique_ptr<CrowdModel> crowd_model_;  ///< moves people_ at the end of each period
  RobotPlant plant_;
  Sensor sensor_;  ///< after people_, robot_, map_: what the planner is told about people
  RunResult result_;
  std::optional<obstacles::ObstacleQuery> walls_;  ///< the body cylinder against the map
  bool planner_map_checked_ = false;
  std::size_t next_goal_ = 0;
  std::uint64_t goal_seq_ = 0;
  std::uint64_t crowd_seq_ = 0;
  const planner::WalkGoal* active_goal_ = nullptr;
  bool alarm_active_ = false;
  bool just_switched_ = false;
  std::optional<Vec2> com_at_3s_;
  LastPlan last_plan_;  ///< the last plan followed from its sample 0, and its continuation
  bool planner_lost_ = false;  ///< the driver reported the planner lost, and no plan came since
  planner::CrowdObservation observation_;
  ProgressMetrics metrics_;  ///< progress and comfort figures, once per period
  std::vector<double> sqp_factorizations_;  ///< SqpStats::factorizations of every fresh plan
};

}  // namespace safewalk::sim
