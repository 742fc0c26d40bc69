// safewalk::sim — the run log: JSON Lines, one object per line.
//
//   {"type":"header","version":3,"tau" (the configured, nominal tau),"scenario":..,"seed":..,"strategy":..,
//    "map":..|null (the map file, resolved),"obstacle_radius":..,"duration":..,"driver":..,
//    "robot":{"com_height","gravity","foot_length","foot_width","stride_W",
//             "stride_L","d0","robot_radius","person_radius"},
//    "samples_per_step","horizon_samples","fov" (D_fov, m),"perception_range"
//    (m: the people whose body meets this circle around the CoM are published),
//    "perception_sensor":{position_noise,velocity_noise,miss_probability,
//    miss_periods,latency,occlusion,occlusion_rays,occlusion_fraction} (the
//    sensor model, perception.hpp; all 0 / "none" / 1: perfect perception),
//    "goals":[{t,mode,velocity,position,max_speed}],
//    "timing":{step_duration_interval (N_s dtau, s),step_rotation_interval
//    (dtheta, degrees),tau_min,tau_max (s),sqp_method,sqp_warm_start,
//    sqp_tolerance,sqp_max_iterations} (the planner's timing settings)}
//   {"type":"step","t","seq","com","com_vel","com_acc","jerk"([x,y] or null on
//    the last line / a failed period),"tau" (the followed plan's: the jerk
//    holds over [t, t + tau], the next line is at t + tau; null when no plan
//    is followed),"sqp" (the fresh plan's planner::SqpStats, same field names:
//    method,newton_iterations,first_feasible_iteration,relaxed,factorizations,
//    factorization_lower_bound,termination,qp_ms,total_ms; null without a
//    fresh plan followed),"cop","support":{x,y,theta,side,
//    start_time,duration},"step_elapsed","status"(plan status or null),
//    "message","plan_strategy","collision_delay","reply"("fresh"|"stale"|"silent"|"error"|
//    "none"),"sample_index","next_footstep"({..}|null),"plan":[first samples
//    1..n {t,com,cop}],"plan_footsteps":[every footstep of the followed plan
//    {x,y,theta,side,start_time,duration}; [0] is the plan's support foot; []
//    when none is followed],"horizon":[the plan's predicted CoM [x, y] at every
//    sample from sample_index to the horizon's end; []],
//    "people":[{id,x,y,vx,vy,radius}],"observed","solve_ms",
//    "iterations","active_set_changes","solves" (the plan's SolveStats: the
//    period's solver work, summed over its solves),"wait_ms","fallback"(null|"previous_plan": a PLAN_SOLVER_FAILURE answer,
//    the previous plan followed at sample_index),"fallback_reason",
//    "plan_state_seq" (the state the followed plan answers; a stopping
//    continuation: that plan's state_seq + 1),"period_lateness_ms" (realtime:
//    how late the period started after its schedule; 0 otherwise),
//    "obstacle_clearance" (the plan's, when a plan is followed; kNoObstacleClearance: none in
//    its range),"measured_obstacle_clearance" (the state's body cylinder to
//    the map, m; null without a map or beyond the world's obstacle_range)}
//   {"type":"event","t","kind":"collision"|"failure"|"alarm"|"goal_reached"|
//    "planner_lost"|"planner_back",...} (planner_lost / planner_back: "detail")
//     a failure "obstacle_contact" also has "clearance" (m, < 0) and "nearest"
//     (the obstacle point nearest to the CoM axis, [x, y])
//   {"type":"summary","scenario",...the run's result (json_io::run_result_json,
//    ResultDetail::Summary),"planner_lost","period_overruns","max_period_lateness_ms"}
// Doubles are written in shortest round-trip form, so a reader recomputes the
// equations from exactly the values the simulator used.
#pragma once

#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"
#include "safewalk/sim/driver.hpp"
#include "safewalk/sim/events.hpp"
#include "safewalk/sim/plant.hpp"
#include "safewalk/sim/run_result.hpp"
#include "safewalk/sim/scenario.hpp"

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace safewalk::sim {

/// The header's "version": the header has timing, the step line tau and sqp
/// (2: plan_footsteps and horizon, the plan's tau the header's).
constexpr int kRunLogVersion = 3;

/// One control period as logged.
struct StepRecord {
  double t = 0.0;
  std::uint64_t seq = 0;
  ComState com;
  std::optional<Vec2> jerk;               ///< applied over [t, t + plan->tau]; none on the last line
  double omega = 0.0;                     ///< for cop = com - com_acc / omega^2
  Footstep support;
  double step_elapsed = 0.0;
  PlanReply::Status reply = PlanReply::Status::Silent;
  bool requested = false;                 ///< a plan was requested this period
  const planner::Plan* plan = nullptr;    ///< the plan followed (nullptr: none)
  int sample_index = 0;
  double wait_ms = 0.0;
  double lateness_ms = 0.0;               ///< realtime: the period's start after its schedule
  std::string fallback_reason;             ///< why an older plan is followed ("" = not)
  std::optional<Footstep> next_footstep;
  const std::vector<Person>* people = nullptr;  ///< everybody at t (ground truth)
  std::size_t observed = 0;               ///< how many of them were published
  std::optional<double> obstacle_clearance;  ///< measured (m), see the file comment
  int logged_plan_samples = 3;            ///< -1: all of them
};

/// The occupancy sidecar of a run log with a map: `log_file` + ".map.json",
/// where scripts/plot_run.py and scripts/check_runlog.py look for it.
std::string map_sidecar_path(const std::string& log_file);

/// Writes the xy footprint of the map's obstacle voxels
/// (obstacles::write_footprint_json) to map_sidecar_path(log_file). Throws
/// std::runtime_error("cannot write ...").
void write_map_sidecar(const obstacles::ObstacleMap& map, const std::string& log_file);

class RunLogWriter {
 public:
  /// Writes to `out` (kept by reference; must outlive the writer).
  explicit RunLogWriter(std::ostream& out);
  /// `map_file`: the resolved map file ("" = no map; the scenario's map name
  /// is written when it has one but no file is given).
  void header(const Scenario& scenario, const planner::PlannerConfig& config,
              const std::string& strategy, const std::string& driver, const std::string& map_file = "");
  void step(const StepRecord& record);
  void event(const EventRecord& record);
  void summary(const Scenario& scenario, const RunResult& result);

 private:
  std::ostream& out_;
};

}  // namespace safewalk::sim
