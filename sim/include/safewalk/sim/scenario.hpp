// safewalk::sim — a scenario: where the robot starts, what it is asked to do,
// who walks around it and what perception reports (config/scenarios/*.yaml).
//
// Read by the strict reader (safewalk::yaml): an unknown or repeated key, a
// value of the wrong type or out of range, a second document (a '---' or
// '...' line) and a file whose last line has no newline (cut short) are
// refused with the file, the key path, the value and the line, e.g.
//   demo.yaml: key 'duration': expected a duration > 0 (s), got '-3' (line 2)
//   demo.yaml: unknown key 'crwd' (expected one of: crowd, ...) (line 7)
// YAML format (units SI; every key is optional, defaults in []):
//   name: demo
//   duration: 20.0               # s [20]
//   seed: 1                      # seeds the crowd generator unless it has its own [1]
//   robot:                       # [the standing start below]
//     com: [0.0, 0.0]            # m; starts at rest
//     support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
//     step_elapsed: 0.0          # s
//   goal:                        # one goal, from t = 0 [velocity 0.5 m/s along x]
//     mode: velocity             # velocity | position | stop
//     velocity: [0.3, 0.0]       # m/s (velocity)
//     position: [5.0, 0.0]       # m (position)
//     max_speed: 0.3             # m/s (position; <= 0: the server's default)
//   goals:                       # or a list of timed goals (instead of goal)
//     - {t: 0.0, mode: velocity, velocity: [0.3, 0.0]}
//     - {t: 10.0, mode: stop}
//   map: corridor                # static obstacles: an OctoMap name or path, resolved by
//                                # obstacles::resolve_map_path from the scenario's folder
//                                # ("corridor" -> <build>/maps/corridor.bt)
//   map_sha256: ab81...9229      # the map file's SHA-256 (64 lower-case hex digits, printed by
//                                # safewalk-mapgen); a map with another digest is refused [any]
//   crowd:
//     model: inattentive         # inattentive | social_force | orca (docs/crowds.md) [inattentive]
//     max_speed_factor: 1.3      # v_max = factor x |desired velocity| [1.3]
//     standing_max_speed: 0.3    # m/s, v_max of a standing person [0.3]
//     social_force: {relaxation_time: 0.5, strength: 25, range: 0.08, wall_strength: 25,
//                    wall_range: 0.08, body_stiffness: 1500, friction: 3000, anisotropy: 0.12,
//                    group_attraction: 3.0, group_threshold: 0.6, wall_cutoff: 2.0, substep: 0.01}
//     orca: {time_horizon: 2.0, wall_time_horizon: 1.0, robot_responsibility: 1.0,
//            wall_cutoff: 2.0, substep: 0.05}
//     people:                    # explicit people
//       - {id: 1, position: [5.0, 0.0], velocity: [-0.5, 0.0], radius: 0.5, group: 0}
//                                # group: people with the same number > 0 walk together [0: alone]
//     generator:                 # and/or a generated crowd (section 8.2)
//       persons: 16
//       speed: 0.5               # m/s, walking along -x
//       area: [2, -4, 12, 4]     # [xmin, ymin, xmax, ymax], m [10 x 8 m ahead of the robot's start]
//       lateral_std: 0.2         # m/s
//       radius: 0.5              # m
//       seed: 7                  # [the scenario's seed]
//       group_sizes: [6, 3, 1]   # weights of units of 1, 2, 3, ... people [[1]: all alone]
//       group_spacing: 1.2       # m between neighbours of a group [1.2]
//       standing_fraction: 0.1   # share of units standing still [0]
//   perception:
//     range: 10.0                # m: people whose body meets this circle around the CoM are published
//     position_uncertainty: -1   # m, D_p sent with each observation (-1: not given)
//     velocity_uncertainty: -1   # m/s, D_v (-1: not given)
//     position_noise: 0.0        # m, std per axis of the reported positions [0, 5]
//     velocity_noise: 0.0        # m/s, std per axis of the reported velocities [0, 5]
//     miss_probability: 0.0      # a person is lost with it, per period [0, 1]
//     miss_periods: 1            # ... for this many periods [1, 1000]
//     latency: 0.0               # s: the observation is of the period nearest t - latency [0, 10]
//     occlusion: none            # none | people | walls | all: who hides people
//     occlusion_rays: 1          # lines of sight per person (1: its centre) [1, 101]
//     occlusion_fraction: 1.0    # share of them blocked that hides a person (0, 1]
//                                # (the sensor model: perception.hpp, docs/perception.md)
#pragma once

#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"
#include "safewalk/sim/crowd.hpp"
#include "safewalk/sim/crowd_models.hpp"
#include "safewalk/sim/perception.hpp"  // PerceptionParams
#include "safewalk/sim/plant.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace safewalk::sim {

/// Malformed scenario: the message names the file, the key and the value.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A goal that becomes active at `time` (s).
struct TimedGoal {
  double time = 0.0;
  planner::WalkGoal goal;
};

struct Scenario {
  std::string name = "unnamed";
  std::string file;                    ///< where it was loaded from ("" if built in code)
  double duration = 20.0;              ///< s
  std::uint64_t seed = 1;
  ComState start_com;                  ///< at rest by default
  Footstep start_support{Vec2(0.0, 0.05), 0.0, planner::Side::Left, 0.0, 0.8};
  double start_step_elapsed = 0.0;     ///< s
  std::vector<TimedGoal> goals;        ///< sorted by time
  std::string map;                     ///< "" = no map
  std::string map_sha256;              ///< the map file's pinned SHA-256; "" = not pinned
  std::vector<Person> people;          ///< explicit people at t = 0
  std::optional<CrowdGeneratorParams> generator;
  /// How the people move (crowd: model and its parameters).
  CrowdModelParams crowd_model;
  /// Group number of each explicit person (parallel to `people`; empty:
  /// everybody alone; 0: alone).
  std::vector<std::uint32_t> people_groups;
  PerceptionParams perception;
};

/// The standing start of the project's conventions with a velocity goal
/// `velocity` from t = 0 and no crowd.
Scenario make_walk_scenario(const Vec2& velocity, double duration);

/// Reads and validates a scenario file; throws ScenarioError.
Scenario load_scenario(const std::string& path);

/// Same from YAML text; `origin` names the source in error messages.
Scenario parse_scenario(const std::string& yaml_text, const std::string& origin);

/// The file of the scenario's map: obstacles::resolve_map_path(scenario.map,
/// folder of scenario.file); "" when the scenario names no map. Throws
/// ScenarioError "<file>: key 'map': map '<name>': file not found (looked in: ...)".
std::string resolve_scenario_map(const Scenario& scenario);

/// Loads the scenario's map as the planner reads it (MapOptions with
/// body_height = robot.body_height); nullptr when the scenario names no map.
/// Throws ScenarioError "<file>: key 'map': <the obstacles::MapError>" for a
/// missing, unreadable, corrupt or empty map, or one whose SHA-256 is not the
/// scenario's map_sha256 (one line, both digests).
std::shared_ptr<const obstacles::ObstacleMap> load_scenario_map(const Scenario& scenario,
                                                                const planner::RobotParams& robot);

/// Everybody at t = 0: the explicit people, then the generated ones (ids
/// continue after the largest explicit id). `groups` (optional) receives
/// one group number per person (0: alone; generated groups are numbered
/// after the largest explicit one).
std::vector<Person> initial_crowd(const Scenario& scenario, std::vector<std::uint32_t>* groups = nullptr);

/// Where a scenario comes from, for messages: its file, else its name.
std::string scenario_origin(const Scenario& scenario);

}  // namespace safewalk::sim
