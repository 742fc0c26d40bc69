#include "safewalk/planner/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace safewalk::planner {
namespace {

struct StrategyName {
  Strategy strategy;
  const char* name;
};
constexpr StrategyName kStrategies[] = {
    {Strategy::EmergencyStop, "emergency_stop"},
    {Strategy::DeferrableStop, "deferrable_stop"},
    {Strategy::Mitigation, "mitigation"},
    {Strategy::MitigationRelaxed, "mitigation_relaxed"},
    {Strategy::CollisionFirst, "collision_first"},
};

// Reads `node[key]` into `value` when present; a non-scalar or unparsable
// value throws ConfigError naming file and key path.
template <typename T>
void read(const YAML::Node& node, const char* key, T& value, const std::string& where) {
  const YAML::Node child = node[key];
  if (!child) return;
  try {
    value = child.as<T>();
  } catch (const YAML::Exception&) {
    std::ostringstream msg;
    msg << where << "." << key << ": cannot read '" << YAML::Dump(child) << "'";
    throw ConfigError(msg.str());
  }
}

std::string positive(const char* key, double v) {
  if (std::isfinite(v) && v > 0.0) return {};
  std::ostringstream msg;
  msg << key << " must be a positive finite number (got " << v << ")";
  return msg.str();
}

std::string non_negative(const char* key, double v) {
  if (std::isfinite(v) && v >= 0.0) return {};
  std::ostringstream msg;
  msg << key << " must be a non-negative finite number (got " << v << ")";
  return msg.str();
}

}  // namespace

const char* to_string(Strategy s) {
  for (const auto& entry : kStrategies)
    if (entry.strategy == s) return entry.name;
  return "unknown";
}

Strategy parse_strategy(const std::string& name) {
  for (const auto& entry : kStrategies)
    if (name == entry.name) return entry.strategy;
  std::string expected;
  for (const auto& entry : kStrategies) expected += std::string(expected.empty() ? "" : ", ") + entry.name;
  throw ConfigError("unknown strategy '" + name + "' (expected one of: " + expected + ")");
}

double RobotParams::omega() const { return std::sqrt(gravity / com_height); }

std::string PlannerConfig::validate() const {
  const std::pair<const char*, double> positives[] = {
      {"robot.com_height", robot.com_height},     {"robot.gravity", robot.gravity},
      {"robot.foot_length", robot.foot_length},   {"robot.foot_width", robot.foot_width},
      {"robot.stride_W", robot.stride_W},         {"robot.stride_L", robot.stride_L},
      {"robot.robot_radius", robot.robot_radius}, {"robot.person_radius", robot.person_radius},
      {"robot.obstacle_radius", robot.obstacle_radius}, {"robot.body_height", robot.body_height},
      {"mpc.tau", mpc.tau},                       {"mpc.jerk_unit", mpc.jerk_unit},                       {"weights.velocity", weights.velocity},
      {"goal.default_max_speed", goal.default_max_speed},
      {"goal.max_speed_limit", goal.max_speed_limit},
      {"goal.max_goal_distance", goal.max_goal_distance},
      {"goal.position_tolerance", goal.position_tolerance},
      {"goal.stop_speed", goal.stop_speed},       {"crowd.fov", crowd.fov},
      {"goal.approach_time", goal.approach_time},
      {"goal.settle_speed", goal.settle_speed},
  };
  for (const auto& [key, v] : positives)
    if (auto e = positive(key, v); !e.empty()) return e;
  const std::pair<const char*, double> non_negatives[] = {
      {"robot.d0", robot.d0},
      {"weights.cop_centre", weights.cop_centre},
      {"weights.jerk", weights.jerk},
      {"weights.capture_point", weights.capture_point},
      {"weights.comfort", weights.comfort},
      {"crowd.position_uncertainty", crowd.position_uncertainty},
      {"crowd.velocity_uncertainty", crowd.velocity_uncertainty},
      {"crowd.comfort_distance", crowd.comfort_distance},
      {"crowd.safety_margin", crowd.safety_margin},
      {"mpc.max_jerk", mpc.max_jerk},
      {"mpc.state_margin", mpc.state_margin},
      {"mpc.reach_speed", mpc.reach_speed},
  };
  for (const auto& [key, v] : non_negatives)
    if (auto e = non_negative(key, v); !e.empty()) return e;
  if (mpc.samples_per_step < 1)
    return "mpc.samples_per_step must be >= 1 (got " + std::to_string(mpc.samples_per_step) + ")";
  if (mpc.horizon_samples < 2 || mpc.horizon_samples > 200)
    return "mpc.horizon_samples must be in [2, 200] (got " + std::to_string(mpc.horizon_samples) + ")";
  if (mpc.min_horizon_samples < 1 || mpc.min_horizon_samples > mpc.horizon_samples)
    return "mpc.min_horizon_samples must be in [1, horizon_samples] (got " +
           std::to_string(mpc.min_horizon_samples) + ")";
  if (crowd.max_people < 0 || crowd.max_people > 100000)
    return "crowd.max_people must be in [0, 100000] (got " + std::to_string(crowd.max_people) + ")";
  if (goal.default_max_speed > goal.max_speed_limit)
    return "goal.default_max_speed exceeds goal.max_speed_limit";
  if (auto e = solver.validate(); !e.empty()) return "solver: " + e;
  return {};
}

PlannerConfig load_config(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) throw ConfigError("config '" + path + "': file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError("config '" + path + "': " + e.what());
  }
  if (!root.IsMap()) throw ConfigError("config '" + path + "': expected a mapping at the top level");
  PlannerConfig c;
  const std::string w = "config '" + path + "': ";
  try {
    if (auto n = root["robot"]) {
      read(n, "com_height", c.robot.com_height, "robot");
      read(n, "gravity", c.robot.gravity, "robot");
      read(n, "foot_length", c.robot.foot_length, "robot");
      read(n, "foot_width", c.robot.foot_width, "robot");
      read(n, "stride_W", c.robot.stride_W, "robot");
      read(n, "stride_L", c.robot.stride_L, "robot");
      read(n, "d0", c.robot.d0, "robot");
      read(n, "robot_radius", c.robot.robot_radius, "robot");
      read(n, "person_radius", c.robot.person_radius, "robot");
      c.robot.obstacle_radius = c.robot.robot_radius;  // default D_robot
      read(n, "obstacle_radius", c.robot.obstacle_radius, "robot");
      read(n, "body_height", c.robot.body_height, "robot");
    }
    if (auto n = root["mpc"]) {
      read(n, "tau", c.mpc.tau, "mpc");
      read(n, "samples_per_step", c.mpc.samples_per_step, "mpc");
      read(n, "horizon_samples", c.mpc.horizon_samples, "mpc");
      read(n, "min_horizon_samples", c.mpc.min_horizon_samples, "mpc");
      read(n, "max_jerk", c.mpc.max_jerk, "mpc");
      read(n, "state_margin", c.mpc.state_margin, "mpc");
      read(n, "terminal_rest", c.mpc.terminal_rest, "mpc");
      read(n, "reach_speed", c.mpc.reach_speed, "mpc");
      read(n, "jerk_unit", c.mpc.jerk_unit, "mpc");
    }
    if (auto n = root["weights"]) {
      read(n, "velocity", c.weights.velocity, "weights");
      read(n, "cop_centre", c.weights.cop_centre, "weights");
      read(n, "jerk", c.weights.jerk, "weights");
      read(n, "capture_point", c.weights.capture_point, "weights");
      read(n, "comfort", c.weights.comfort, "weights");
    }
    if (auto n = root["crowd"]) {
      read(n, "fov", c.crowd.fov, "crowd");
      read(n, "position_uncertainty", c.crowd.position_uncertainty, "crowd");
      read(n, "velocity_uncertainty", c.crowd.velocity_uncertainty, "crowd");
      read(n, "comfort_distance", c.crowd.comfort_distance, "crowd");
      read(n, "safety_margin", c.crowd.safety_margin, "crowd");
      read(n, "max_people", c.crowd.max_people, "crowd");
      read(n, "split_uncertainty", c.crowd.split_uncertainty, "crowd");
    }
    if (auto n = root["goal"]) {
      read(n, "default_max_speed", c.goal.default_max_speed, "goal");
      read(n, "max_speed_limit", c.goal.max_speed_limit, "goal");
      read(n, "max_goal_distance", c.goal.max_goal_distance, "goal");
      read(n, "position_tolerance", c.goal.position_tolerance, "goal");
      read(n, "stop_speed", c.goal.stop_speed, "goal");
      read(n, "approach_time", c.goal.approach_time, "goal");
      read(n, "settle_speed", c.goal.settle_speed, "goal");
    }
    if (auto n = root["solver"]) {
      read(n, "feasibility_tolerance", c.solver.feasibility_tolerance, "solver");
      read(n, "dual_tolerance", c.solver.dual_tolerance, "solver");
      read(n, "max_iterations", c.solver.max_iterations, "solver");
      read(n, "max_active_set_changes", c.solver.max_active_set_changes, "solver");
      read(n, "time_limit", c.solver.time_limit, "solver");
      read(n, "regularization", c.solver.regularization, "solver");
      read(n, "identification_weight", c.solver.identification_weight, "solver");
    }
    std::string strategy;
    read(root, "strategy", strategy, "");
    if (!strategy.empty()) c.strategy = parse_strategy(strategy);
    read(root, "map", c.map_file, "");
  } catch (const ConfigError& e) {
    throw ConfigError(w + e.what());
  }
  if (!c.map_file.empty() && fs::path(c.map_file).is_relative()) {
    const fs::path candidate = fs::path(path).parent_path() / c.map_file;
    if (fs::exists(candidate)) c.map_file = candidate.string();
  }
  if (auto e = c.validate(); !e.empty()) throw ConfigError(w + e);
  return c;
}

}  // namespace safewalk::planner
