#include "safewalk/planner/config.hpp"

#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/yaml/reader.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

namespace safewalk::planner {
namespace {

constexpr yaml::Name<Strategy> kStrategies[] = {
    {Strategy::EmergencyStop, "emergency_stop"},
    {Strategy::DeferrableStop, "deferrable_stop"},
    {Strategy::Mitigation, "mitigation"},
    {Strategy::MitigationRelaxed, "mitigation_relaxed"},
    {Strategy::CollisionFirst, "collision_first"},
};

constexpr yaml::Name<SqpMethod> kSqpMethods[] = {
    {SqpMethod::Safe, "safe"},
    {SqpMethod::LineSearch, "line_search"},
};
constexpr yaml::Name<SqpWarmStart> kSqpWarmStarts[] = {
    {SqpWarmStart::Shifted, "shifted"},
    {SqpWarmStart::TwoSteps, "two_steps"},
};
// Safe SQP: the widest yaw box, degrees (the step offset dd of (7.16c) grows
// up to a relative rotation of atan(l / w), 59.7 degrees for the thesis's
// foot), and the largest Newton iteration budget per problem.
constexpr double kMaxRotationInterval = 60.0;
constexpr int kMaxSqpIterations = 1000;


template <typename E, std::size_t N>
const char* name_of(const yaml::Name<E> (&names)[N], E value) {
  for (const auto& entry : names)
    if (entry.value == value) return entry.name;
  return "unknown";
}

// The plausible ranges of config.hpp (and config/server.yaml's comments).
constexpr double kMaxRadius = 5.0;     // m, largest body, person or obstacle-cylinder radius
constexpr double kMaxWeight = 1e8;     // largest objective weight (relative to the others)
constexpr int kMaxSolverCount = 10000000;  // largest iteration / active-set-change budget
constexpr double kMaxObservationAge = 3600.0;  // s, largest crowd.max_age

// One numeric or boolean parameter of server.yaml: where it is and what it accepts.
struct Param {
  const char* section;                 // "robot", "mpc", ...
  const char* key;
  double* number = nullptr;            // exactly one of number, integer, flag
  int* integer = nullptr;
  bool* flag = nullptr;
  yaml::Range range{};                 // number, integer
  const double* default_from = nullptr;  // absent: takes this parameter's value (read before it)
};

Param number(const char* section, const char* key, double& v, yaml::Range range,
             const double* default_from = nullptr) {
  Param p{section, key};
  p.number = &v;
  p.range = range;
  p.default_from = default_from;
  return p;
}
Param integer(const char* section, const char* key, int& v, int min, int max) {
  Param p{section, key};
  p.integer = &v;
  p.range = yaml::closed(min, max);
  return p;
}
Param flag(const char* section, const char* key, bool& v) {
  Param p{section, key};
  p.flag = &v;
  return p;
}

// Every parameter of `c`, in the order of config/server.yaml.
std::vector<Param> params(PlannerConfig& c) {
  using yaml::above;
  using yaml::closed;
  using yaml::open;
  using yaml::open_closed;
  RobotParams& r = c.robot;
  MpcParams& m = c.mpc;
  Weights& w = c.weights;
  CrowdParams& p = c.crowd;
  GoalParams& g = c.goal;
  solver::Settings& s = c.solver;
  return {
      number("robot", "com_height", r.com_height, closed(0.2, 3.0, "m")),
      number("robot", "gravity", r.gravity, closed(1.0, 30.0, "m/s^2")),
      number("robot", "foot_length", r.foot_length, open_closed(0.0, 1.0, "m")),
      number("robot", "foot_width", r.foot_width, open_closed(0.0, 1.0, "m")),
      number("robot", "stride_W", r.stride_W, open_closed(0.0, 2.0, "m")),
      number("robot", "stride_L", r.stride_L, open_closed(0.0, 2.0, "m")),
      number("robot", "d0", r.d0, closed(0.0, 1.0, "m")),
      number("robot", "robot_radius", r.robot_radius, open(0.0, kMaxRadius, "m")),
      number("robot", "person_radius", r.person_radius, open(0.0, kMaxRadius, "m")),
      number("robot", "obstacle_radius", r.obstacle_radius, open(0.0, kMaxRadius, "m"), &r.robot_radius),
      number("robot", "body_height", r.body_height, open_closed(0.0, 5.0, "m")),
      number("mpc", "tau", m.tau, closed(0.01, 1.0, "s")),
      integer("mpc", "samples_per_step", m.samples_per_step, 1, 100),
      integer("mpc", "horizon_samples", m.horizon_samples, 2, 200),
      integer("mpc", "min_horizon_samples", m.min_horizon_samples, 1, 200),
      flag("mpc", "terminal_rest", m.terminal_rest),
      number("mpc", "max_jerk", m.max_jerk, closed(0.0, 1e4, "m/s^3")),
      number("mpc", "jerk_unit", m.jerk_unit, closed(1e-3, 1e4, "m/s^3")),
      number("mpc", "reach_speed", m.reach_speed, closed(0.0, 10.0, "m/s")),
      number("mpc", "state_margin", m.state_margin, closed(0.0, 1.0, "m")),
      // Safe SQP (docs/safe_sqp.md).
      number("mpc", "step_duration_interval", m.step_duration_interval, closed(0.0, 1.0, "s")),
      number("mpc", "step_rotation_interval", m.step_rotation_interval, closed(0.0, kMaxRotationInterval, "degrees")),
      number("mpc", "tau_min", m.tau_min, closed(0.01, 1.0, "s"), &m.tau),
      number("mpc", "tau_max", m.tau_max, closed(0.01, 1.0, "s"), &m.tau),
      number("weights", "velocity", w.velocity, open_closed(0.0, kMaxWeight)),
      number("weights", "cop_centre", w.cop_centre, closed(0.0, kMaxWeight)),
      number("weights", "jerk", w.jerk, closed(0.0, kMaxWeight)),
      number("weights", "capture_point", w.capture_point, closed(0.0, kMaxWeight)),
      number("weights", "comfort", w.comfort, closed(0.0, kMaxWeight)),
      number("weights", "duration", w.duration, closed(0.0, kMaxWeight)),  // Safe SQP
      number("weights", "heading", w.heading, closed(0.0, kMaxWeight)),    // Safe SQP
      number("crowd", "fov", p.fov, open_closed(0.0, 100.0, "m")),
      number("crowd", "position_uncertainty", p.position_uncertainty, closed(0.0, 5.0, "m")),
      number("crowd", "velocity_uncertainty", p.velocity_uncertainty, closed(0.0, 5.0, "m/s")),
      number("crowd", "comfort_distance", p.comfort_distance, closed(0.0, 10.0, "m")),
      number("crowd", "safety_margin", p.safety_margin, closed(0.0, 1.0, "m")),
      flag("crowd", "split_uncertainty", p.split_uncertainty),
      integer("crowd", "max_people", p.max_people, 0, 100000),
      number("crowd", "max_age", p.max_age, open_closed(0.0, kMaxObservationAge, "s")),
      number("goal", "default_max_speed", g.default_max_speed, open_closed(0.0, 5.0, "m/s")),
      number("goal", "max_speed_limit", g.max_speed_limit, open_closed(0.0, 5.0, "m/s")),
      number("goal", "max_goal_distance", g.max_goal_distance, open_closed(0.0, 1e6, "m")),
      number("goal", "position_tolerance", g.position_tolerance, open_closed(0.0, 5.0, "m")),
      number("goal", "stop_speed", g.stop_speed, open_closed(0.0, 1.0, "m/s")),
      number("goal", "settle_speed", g.settle_speed, open_closed(0.0, 1.0, "m/s")),
      number("goal", "approach_time", g.approach_time, open_closed(0.0, 60.0, "s")),
      // Safe SQP; sqp.method and sqp.warm_start are names (sqp_choices).
      number("sqp", "tolerance", c.sqp.tolerance, open_closed(0.0, 1e-2)),
      integer("sqp", "max_iterations", c.sqp.max_iterations, 1, kMaxSqpIterations),
      number("solver", "feasibility_tolerance", s.feasibility_tolerance, open_closed(0.0, 1e-2)),
      number("solver", "dual_tolerance", s.dual_tolerance, open_closed(0.0, 1e-2)),
      integer("solver", "max_iterations", s.max_iterations, 1, kMaxSolverCount),
      integer("solver", "max_active_set_changes", s.max_active_set_changes, 1, kMaxSolverCount),
      integer("solver", "period_max_iterations", c.period_budget.max_iterations, 0, kMaxSolverCount),
      integer("solver", "period_max_active_set_changes", c.period_budget.max_active_set_changes, 0,
              kMaxSolverCount),
      number("solver", "time_limit", s.time_limit, closed(0.0, 60.0, "s")),
      number("solver", "regularization", s.regularization, closed(0.0, 1.0)),
      number("solver", "identification_weight", s.identification_weight, yaml::Range{0.0, 1.0, false, true, ""}),
  };
}

// The shortest text that reads back to the same double (0.8, not 0.80000000000000004).
std::string shortest_text(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// The Safe SQP keys checked against each other and against this build, as
// validate() words them ("" when none).
std::string sqp_problem(const MpcParams& m, const SqpParams& q) {
  if (m.tau_min > m.tau_max) return "mpc.tau_min must be at most mpc.tau_max (got " + number_text(m.tau_min) + " > " + number_text(m.tau_max) + ")";
  if (m.tau < m.tau_min || m.tau > m.tau_max)
    return "mpc.tau must be in [mpc.tau_min, mpc.tau_max] = [" + number_text(m.tau_min) + ", " + number_text(m.tau_max) +
           "] s (got " + number_text(m.tau) + ")";
  (void)q;  // both methods are built (sqp.cpp, line_search_sqp.cpp)
  return {};
}

}  // namespace

const char* to_string(SqpMethod m) { return name_of(kSqpMethods, m); }
const char* to_string(SqpWarmStart w) { return name_of(kSqpWarmStarts, w); }

const char* to_string(Strategy s) {
  for (const auto& entry : kStrategies)
    if (entry.value == s) return entry.name;
  return "unknown";
}

Strategy parse_strategy(const std::string& name) {
  for (const auto& entry : kStrategies)
    if (name == entry.name) return entry.value;
  std::string expected;
  for (const auto& entry : kStrategies) expected += std::string(expected.empty() ? "" : ", ") + entry.name;
  throw ConfigError("unknown strategy '" + name + "' (expected one of: " + expected + ")");
}

double RobotParams::omega() const { return std::sqrt(gravity / com_height); }

std::string PlannerConfig::validate() const {
  PlannerConfig copy = *this;
  for (const Param& p : params(copy)) {
    if (p.flag) continue;
    const double v = p.number ? *p.number : static_cast<double>(*p.integer);
    if (p.range.contains(v)) continue;
    return std::string(p.section) + "." + p.key + " must be " + p.range.text() + " (got " + number_text(v) + ")";
  }
  if (mpc.min_horizon_samples > mpc.horizon_samples)
    return "mpc.min_horizon_samples must be in [1, horizon_samples] (got " +
           std::to_string(mpc.min_horizon_samples) + ")";
  if (goal.default_max_speed > goal.max_speed_limit)
    return "goal.default_max_speed exceeds goal.max_speed_limit";
  if (auto e = solver.validate(); !e.empty()) return "solver: " + e;
  if (auto e = sqp_problem(mpc, sqp); !e.empty()) return e;
  return {};
}

namespace {

// The names of the sqp section (the numbers are Params).
void sqp_choices(YAML::Emitter& out, const SqpParams& sqp) {
  out << YAML::Key << "method" << YAML::Value << to_string(sqp.method);
  out << YAML::Key << "warm_start" << YAML::Value << to_string(sqp.warm_start);
}

}  // namespace

std::string to_yaml(const PlannerConfig& config) {
  PlannerConfig c = config;
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "strategy" << YAML::Value << to_string(c.strategy);
  out << YAML::Key << "map" << YAML::Value << c.map_file;
  if (!c.map_sha256.empty()) out << YAML::Key << "map_sha256" << YAML::Value << c.map_sha256;
  std::string section;
  for (const Param& p : params(c)) {
    if (section != p.section) {
      if (section == "sqp") sqp_choices(out, c.sqp);
      if (!section.empty()) out << YAML::EndMap;
      section = p.section;
      out << YAML::Key << section << YAML::Value << YAML::BeginMap;
    }
    out << YAML::Key << p.key << YAML::Value;
    if (p.number)
      out << shortest_text(*p.number);
    else if (p.integer)
      out << *p.integer;
    else
      out << *p.flag;
  }
  if (section == "sqp") sqp_choices(out, c.sqp);
  if (!section.empty()) out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

namespace {

// A pinned map (map_sha256): the file the server will load (the map resolved
// from the config's folder, as safewalk-server resolves it) has that digest.
void check_pinned_map(const yaml::Map& root, const PlannerConfig& c, const std::string& config_path, MapPin pin) {
  if (!obstacles::is_sha256_hex(c.map_sha256))
    root.fail("map_sha256", "expected the map's SHA-256 (64 lower-case hex digits, as safewalk-mapgen prints it)");
  if (c.map_file.empty()) root.fail("map_sha256", "expected no pin: 'map' names no map");
  if (pin == MapPin::Defer) return;
  std::string actual, file;
  try {
    file = obstacles::resolve_map_path(c.map_file, std::filesystem::path(config_path).parent_path().string());
    actual = obstacles::file_sha256(file);
  } catch (const obstacles::MapError& e) {
    root.fail("map_sha256", std::string("cannot check the pinned map: ") + e.what());
  }
  if (actual != c.map_sha256) root.fail("map_sha256", "expected the SHA-256 of map '" + file + "', " + actual);
}

}  // namespace

PlannerConfig load_config(const std::string& path, MapPin pin) {
  namespace fs = std::filesystem;
  const std::string origin = "config '" + path + "'";
  if (!fs::exists(path)) throw ConfigError(origin + ": file not found");
  PlannerConfig c;
  try {
    const yaml::Document doc = yaml::Document::load(path, origin);
    const yaml::Map root = doc.root();
    c.strategy = root.choice("strategy", kStrategies, c.strategy);
    c.map_file = root.text("map", c.map_file);
    c.map_sha256 = root.text("map_sha256", c.map_sha256);
    if (!c.map_sha256.empty()) check_pinned_map(root, c, path, pin);
    std::map<std::string, std::optional<yaml::Map>> sections;
    for (const Param& p : params(c)) {
      auto section = sections.find(p.section);
      if (section == sections.end()) section = sections.emplace(p.section, root.optional_map(p.section)).first;
      if (p.default_from) *p.number = *p.default_from;
      if (!section->second) continue;
      const yaml::Map& m = *section->second;
      if (p.number)
        *p.number = m.number(p.key, p.range, *p.number);
      else if (p.integer)
        *p.integer = m.integer(p.key, static_cast<int>(p.range.min), static_cast<int>(p.range.max), *p.integer);
      else
        *p.flag = m.boolean(p.key, *p.flag);
    }
    // The parameters checked against each other, refused at their line when
    // the file gives them (validate() below words it for a config in code).
    const auto refuse = [&](const char* section, const char* key, const std::string& what) {
      const auto& m = sections.at(section);
      if (m && m->has(key)) m->fail(key, what);
    };
    if (c.mpc.min_horizon_samples > c.mpc.horizon_samples)
      refuse("mpc", "min_horizon_samples",
             "expected at most mpc.horizon_samples = " + std::to_string(c.mpc.horizon_samples));
    if (c.goal.default_max_speed > c.goal.max_speed_limit)
      refuse("goal", "default_max_speed", "expected at most goal.max_speed_limit = " + number_text(c.goal.max_speed_limit));
    // Safe SQP: the names of the sqp section, tau within its bounds, and the
    // choices this build does not implement.
    if (const auto& m = sections.at("sqp")) {
      c.sqp.method = m->choice("method", kSqpMethods, c.sqp.method);
      c.sqp.warm_start = m->choice("warm_start", kSqpWarmStarts, c.sqp.warm_start);
    }
    const auto& mpc = sections.at("mpc");
    if (c.mpc.tau_min > c.mpc.tau_max && mpc && mpc->has("tau_min") && mpc->has("tau_max"))
      refuse("mpc", "tau_min", "expected at most mpc.tau_max = " + number_text(c.mpc.tau_max));
    if (c.mpc.tau < c.mpc.tau_min) {
      refuse("mpc", "tau", "expected at least mpc.tau_min = " + number_text(c.mpc.tau_min));
      refuse("mpc", "tau_min", "expected at most mpc.tau = " + number_text(c.mpc.tau));
    }
    if (c.mpc.tau > c.mpc.tau_max) {
      refuse("mpc", "tau", "expected at most mpc.tau_max = " + number_text(c.mpc.tau_max));
      refuse("mpc", "tau_max", "expected at least mpc.tau = " + number_text(c.mpc.tau));
    }
    doc.finish();
  } catch (const yaml::Error& e) {
    throw ConfigError(e.what());
  }
  if (!c.map_file.empty() && fs::path(c.map_file).is_relative()) {
    const fs::path candidate = fs::path(path).parent_path() / c.map_file;
    if (fs::exists(candidate)) c.map_file = candidate.string();
  }
  if (auto e = c.validate(); !e.empty()) throw ConfigError(origin + ": " + e);
  return c;
}

}  // namespace safewalk::planner
