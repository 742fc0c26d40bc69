#include "safewalk/sim/world.hpp"

#include "world_run.hpp"

#include <cmath>
#include <utility>

namespace safewalk::sim {

double omega_of(const RobotParams& robot) { return std::sqrt(robot.gravity / robot.com_height); }

World::World(Scenario scenario, planner::PlannerConfig config, WorldOptions options,
             std::shared_ptr<const obstacles::ObstacleMap> map)
    : scenario_(std::move(scenario)),
      config_(std::move(config)),
      options_(std::move(options)),
      map_(std::move(map)) {
  const std::string where = scenario_origin(scenario_);
  if (!(scenario_.duration > 0.0))
    throw ScenarioError(where + ": key 'duration': expected > 0, got " +
                        std::to_string(scenario_.duration));
  if (!(config_.mpc.tau > 0.0))
    throw ScenarioError(where + ": the configuration's tau must be > 0");
  const auto& robot = config_.robot;
  const double omega = omega_of(robot);
  const ComState& x = scenario_.start_com;
  const auto cop = check_cop_in_support(robot, scenario_.start_support,
                                        centre_of_pressure(x, omega), options_.constraint_tolerance);
  if (!cop.satisfied)
    throw ScenarioError(where + ": key 'robot': the start state violates " + cop.detail);
  const auto com = check_com_in_region(robot, scenario_.start_support, x.position,
                                       options_.constraint_tolerance);
  if (!com.satisfied)
    throw ScenarioError(where + ": key 'robot': the start state violates " + com.detail);
  if (scenario_.generator) {
    scenario_.generator->robot_position = x.position;
    scenario_.generator->robot_radius = robot.robot_radius;
  }
  (void)initial_crowd(scenario_);  // throws ScenarioError on bad generator parameters
  if (const std::string problem = validate(scenario_.crowd_model); !problem.empty())
    throw ScenarioError(where + ": key 'crowd': " + problem);
  if (!scenario_.people_groups.empty() && scenario_.people_groups.size() != scenario_.people.size())
    throw ScenarioError(where + ": key 'crowd.people': one group number per person expected");
  if (!map_) map_ = load_scenario_map(scenario_, robot);  // nullptr when it names none
  if (map_ && !(robot.obstacle_radius > 0.0))
    throw ScenarioError(where + ": the configuration's robot.obstacle_radius must be > 0 with a map, got " +
                        std::to_string(robot.obstacle_radius));
}

RunResult World::run(PlanDriver& driver, RunLogWriter* log) {
  return WorldRun(scenario_, config_, options_, map_, driver, log).run();
}

}  // namespace safewalk::sim
