// safewalk::sim — the world: one robot plant, a crowd (inattentive by default) and
// perception, stepped period by period against a planning driver; each period
// lasts the followed plan's tau (the configured tau with fixed timing, the
// plan's tau* with Safe SQP's variable timing). The same code runs
// behind safewalk-sim (DDS driver) and safewalk-eval (in-process driver).
//
// One control period at time t (state seq k), in three phases (the run's
// state and the phases: WorldRun in the library's sources):
//   1. observe and check: due goals are sent; the state at t is checked:
//      collision with a person (|c - m| < D_robot + D_person), contact with a
//      static obstacle of the map (the body cylinder of radius
//      obstacle_radius around the CoM against the obstacle voxels:
//      obstacles::ObstacleQuery::distance - radius < -constraint_tolerance),
//      CoP in the support foot (7.11a), CoM in its region (7.11b), and the
//      last footstep (7.11c) if the feet switched; a failure, or the last
//      period start whose period of the latest tau would end past the
//      scenario's duration (s; t = duration when the periods add up to it),
//      ends the run with a last step line whose jerk is null;
//   2. exchange with the planner: the crowd observation (the run's Sensor,
//      perception.hpp: by default the people whose body meets the perception
//      circle, exactly) then the state are sent; the reply is
//      validated (answers seq k, has samples, a tau > 0, samples[0] is the state,
//      footsteps[0] is the support foot, finite jerk, status not
//      PLAN_INVALID_INPUT); a PLAN_SOLVER_FAILURE answer without samples
//      makes the robot follow the previous plan at this period's sample (as
//      the IDL says) while that plan lasts; a silent planner or an invalid
//      plan ends the run, and so does a fresh plan that reports no obstacle
//      in range (obstacle_clearance = kNoObstacleClearance) while the map has one within
//      planner_map_check of the CoM: the planner has no map (safewalk-server
//      started without --map);
//   3. apply: the alarm raised when collision_delay >= 0 after a period
//      without, the step logged, the jerk applied for the plan's tau (exact
//      integration), the support switched to the plan's next footstep (its
//      position and yaw) when the support's planned duration ends, the
//      clock, metrics and people advanced by that tau (the people by the
//      scenario's crowd model, crowd_models.hpp: constant velocity by
//      default; the others see the robot as a disc of radius D_robot moving
//      at the CoM's velocity of the period's start).
// Constraints are checked at the control instants only, like the thesis's
// constraints at the samples (7.2.1).
#pragma once

#include "safewalk/planner/config.hpp"
#include "safewalk/sim/constraints.hpp"
#include "safewalk/sim/driver.hpp"
#include "safewalk/sim/perception.hpp"  // perceive(), the sensor model
#include "safewalk/sim/plant.hpp"
#include "safewalk/sim/run_result.hpp"
#include "safewalk/sim/scenario.hpp"

#include <memory>
#include <string>
#include <vector>

namespace safewalk::sim {

class RunLogWriter;

struct WorldOptions {
  /// Slack (m) on (7.11a-c) before a violation counts as a failure: the plan
  /// satisfies them at solver precision and the plant reproduces the plan's
  /// model exactly.
  double constraint_tolerance = 1e-6;
  /// |samples[0].com - c| (m) above which a plan does not answer the state.
  double state_match_tolerance = 1e-6;
  /// End the run at the first failure (thesis 8.2).
  bool stop_at_failure = true;
  /// Plan samples (1..n) copied into each step line of the log; -1 = all.
  int logged_plan_samples = 3;
  /// Name of the safe navigation strategy for the log header.
  std::string strategy;
  /// m: the measured obstacle clearance is computed within this distance of
  /// the CoM axis (farther: logged null).
  double obstacle_range = 10.0;
  /// m, axis distance: a fresh plan reporting no obstacle in range while an
  /// obstacle is closer than this to the CoM means the planner has no map (its
  /// range is 3 m and samples[0] is the CoM).
  double planner_map_check = 2.5;
};

class World {
 public:
  /// `config` gives the robot's parameters (obstacle_radius, body_height),
  /// tau and the goal tolerances. `map`: the static obstacles; when null and
  /// the scenario names a map, it is loaded here (load_scenario_map). Give the
  /// same map to the planner (map()). Throws ScenarioError when the scenario
  /// cannot start (start state outside (7.11a-b), crowd generator parameters,
  /// duration <= 0, a missing or corrupt map). A start in contact with an
  /// obstacle is not refused: it is the run's failure at t = 0.
  World(Scenario scenario, planner::PlannerConfig config, WorldOptions options = {},
        std::shared_ptr<const obstacles::ObstacleMap> map = nullptr);

  /// Runs the scenario from its start to its end or to the first failure.
  /// Writes the header, step, event and summary lines when `log` is given.
  RunResult run(PlanDriver& driver, RunLogWriter* log = nullptr);

  const Scenario& scenario() const { return scenario_; }
  const planner::PlannerConfig& config() const { return config_; }
  /// The static map of the run (nullptr: none); map()->source() is its file.
  const std::shared_ptr<const obstacles::ObstacleMap>& map() const { return map_; }

 private:
  Scenario scenario_;
  planner::PlannerConfig config_;
  WorldOptions options_;
  std::shared_ptr<const obstacles::ObstacleMap> map_;
};

/// omega = sqrt(g / c_z) of (7.3), computed here so that the world does not
/// depend on the planner's implementation.
double omega_of(const RobotParams& robot);

}  // namespace safewalk::sim
