// safewalk::client — JSON encoding of the wire types.
#include "safewalk/client/json.hpp"

#include "safewalk/client/convert.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

namespace safewalk::client {

namespace {

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

template <class T>
nlohmann::json array(const std::vector<T>& items) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& item : items) out.push_back(to_json(item));
  return out;
}

}  // namespace

nlohmann::json to_json(const safewalk::Vec2& v) { return {{"x", number(v.x())}, {"y", number(v.y())}}; }

nlohmann::json to_json(const safewalk::Footstep& f) {
  return {{"position", to_json(f.position())}, {"theta", number(f.theta())},
          {"side", to_string(f.side())},       {"start_time", number(f.start_time())},
          {"duration", number(f.duration())}};
}

nlohmann::json to_json(const safewalk::Person& p) {
  return {{"id", p.id()},
          {"position", to_json(p.position())},
          {"velocity", to_json(p.velocity())},
          {"radius", number(p.radius())}};
}

nlohmann::json to_json(const safewalk::PlanSample& s) {
  return {{"time", number(s.time())},
          {"com", to_json(s.com())},
          {"com_velocity", to_json(s.com_velocity())},
          {"com_acceleration", to_json(s.com_acceleration())},
          {"cop", to_json(s.cop())},
          {"jerk", to_json(s.jerk())}};
}

nlohmann::json to_json(const safewalk::SolveStats& s) {
  return {{"solve_ms", number(s.solve_ms())},
          {"iterations", s.iterations()},
          {"active_set_changes", s.active_set_changes()},
          {"levels", s.levels()},
          {"solves", s.solves()},
          {"iterations_max", s.iterations_max()},
          {"active_set_changes_max", s.active_set_changes_max()}};
}

nlohmann::json to_json(const safewalk::SqpStats& q) {
  return {{"method", q.method()},
          {"newton_iterations", q.newton_iterations()},
          {"first_feasible_iteration", q.first_feasible_iteration()},
          {"relaxed", q.relaxed()},
          {"factorizations", q.factorizations()},
          {"factorization_lower_bound", q.factorization_lower_bound()},
          {"termination", q.termination()},
          {"qp_ms", number(q.qp_ms())},
          {"total_ms", number(q.total_ms())}};
}

nlohmann::json to_json(const safewalk::RobotState& s) {
  return {{"robot_id", s.robot_id()},
          {"seq", s.seq()},
          {"stamp", number(s.stamp())},
          {"com", to_json(s.com())},
          {"com_velocity", to_json(s.com_velocity())},
          {"com_acceleration", to_json(s.com_acceleration())},
          {"support", to_json(s.support())},
          {"step_elapsed", number(s.step_elapsed())}};
}

nlohmann::json to_json(const safewalk::CrowdObservation& c) {
  return {{"robot_id", c.robot_id()},
          {"seq", c.seq()},
          {"stamp", number(c.stamp())},
          {"position_uncertainty", number(c.position_uncertainty())},
          {"velocity_uncertainty", number(c.velocity_uncertainty())},
          {"people", array(c.people())}};
}

nlohmann::json to_json(const safewalk::WalkGoal& g) {
  return {{"robot_id", g.robot_id()},
          {"seq", g.seq()},
          {"mode", to_string(g.mode())},
          {"velocity", to_json(g.velocity())},
          {"position", to_json(g.position())},
          {"max_speed", number(g.max_speed())}};
}

nlohmann::json to_json(const safewalk::WalkPlan& p) {
  return {{"robot_id", p.robot_id()},
          {"seq", p.seq()},
          {"state_seq", p.state_seq()},
          {"stamp", number(p.stamp())},
          {"status", to_string(p.status())},
          {"message", p.message()},
          {"collision_delay", p.collision_delay()},
          {"collision_velocity_robot", number(p.collision_velocity_robot())},
          {"collision_velocity_person", number(p.collision_velocity_person())},
          {"wire_version", p.wire_version()},
          {"strategy", p.strategy()},
          {"tau", number(p.tau())},
          {"obstacle_clearance", number(p.obstacle_clearance())},
          {"samples", array(p.samples())},
          {"footsteps", array(p.footsteps())},
          {"stats", to_json(p.stats())},
          {"goal_seq", p.goal_seq()},
          {"goal_fate", to_string(p.goal_fate())},
          {"goal_message", p.goal_message()},
          {"stop_samples", array(p.stop_samples())},
          {"stop_footsteps", array(p.stop_footsteps())},
          {"sqp", to_json(p.sqp())}};
}

nlohmann::json to_json(const safewalk::ServerDiagnostics& d) {
  return {{"robot_id", d.robot_id()},
          {"seq", d.seq()},
          {"version", d.version()},
          {"wire_version", d.wire_version()},
          {"strategy", d.strategy()},
          {"uptime", number(d.uptime())},
          {"plans", d.plans()},
          {"states", d.states()},
          {"states_refused", d.states_refused()},
          {"goals", d.goals()},
          {"goals_refused", d.goals_refused()},
          {"crowds", d.crowds()},
          {"crowds_refused", d.crowds_refused()},
          {"inputs_skipped", d.inputs_skipped()},
          {"solver_failures", d.solver_failures()},
          {"window", number(d.window())},
          {"window_plans", d.window_plans()},
          {"solve_ms_p50", number(d.solve_ms_p50())},
          {"solve_ms_p99", number(d.solve_ms_p99())},
          {"solve_ms_max", number(d.solve_ms_max())},
          {"last_status", to_string(d.last_status())},
          {"last_message", d.last_message()},
          {"states_skipped", d.states_skipped()},
          {"second_writer_samples", d.second_writer_samples()},
          {"sessions", d.sessions()}};
}

// ---- from_json ------------------------------------------------------------

namespace {

constexpr std::size_t kShownValueChars = 60;  // an offending value is quoted up to this length
constexpr std::uint32_t kEnumNamesMax = 64;   // enums are searched for names among 0..kEnumNamesMax-1

// What an error message says the offending value is.
std::string shown(const nlohmann::json& j) {
  if (j.is_object()) return "an object";
  if (j.is_array()) return "an array";
  std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > kShownValueChars) text = text.substr(0, kShownValueChars) + "...";
  return text;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw JsonError((path.empty() ? std::string("(top level)") : path) + ": " + what);
}

[[noreturn]] void fail(const std::string& path, const std::string& expected, const nlohmann::json& got) {
  fail(path, "expected " + expected + ", got " + shown(got));
}

std::string join(const std::string& path, const std::string& name) { return path.empty() ? name : path + "." + name; }

double number_of(const nlohmann::json& j, const std::string& path) {
  if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!j.is_number()) fail(path, "a number", j);
  return j.get<double>();
}

template <class U>
U integer_of(const nlohmann::json& j, const std::string& path) {
  using limits = std::numeric_limits<U>;
  const std::string range = "an integer in [" + std::to_string(limits::min()) + ", " + std::to_string(limits::max()) + "]";
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (v > static_cast<std::uint64_t>(limits::max())) fail(path, range, j);
    return static_cast<U>(v);
  }
  if (j.is_number_integer()) {  // signed (a parsed one is negative)
    const auto v = j.get<std::int64_t>();
    if (v < static_cast<std::int64_t>(limits::min()) ||
        (v > 0 && static_cast<std::uint64_t>(v) > static_cast<std::uint64_t>(limits::max())))
      fail(path, range, j);
    return static_cast<U>(v);
  }
  fail(path, range, j);
}

// The enum value whose IDL name (to_string) is j.
template <class E>
E enum_of(const nlohmann::json& j, const std::string& path) {
  std::vector<std::string> names;
  for (std::uint32_t v = 0; v < kEnumNamesMax; ++v) {
    const std::string name = to_string(static_cast<E>(v));
    if (name.rfind("UNKNOWN(", 0) == 0) break;
    if (j.is_string() && j.get<std::string>() == name) return static_cast<E>(v);
    names.push_back(name);
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  fail(path, "one of " + list, j);
}

// The fields of one JSON object: unknown fields are refused on construction,
// missing ones when they are read.
class Fields {
 public:
  Fields(const nlohmann::json& j, const std::string& path, std::initializer_list<const char*> names)
      : j_(j), path_(path) {
    if (!j.is_object()) fail(path, "an object", j);
    for (auto it = j.begin(); it != j.end(); ++it)
      if (std::none_of(names.begin(), names.end(), [&](const char* n) { return it.key() == n; }))
        fail(path, "unknown field '" + it.key() + "'");
  }

  double number(const char* name) const { return number_of(at(name), join(path_, name)); }
  template <class U>
  U integer(const char* name) const {
    return integer_of<U>(at(name), join(path_, name));
  }
  template <class E>
  E enumeration(const char* name) const {
    return enum_of<E>(at(name), join(path_, name));
  }
  bool boolean(const char* name) const {
    const nlohmann::json& v = at(name);
    if (!v.is_boolean()) fail(join(path_, name), "true or false", v);
    return v.get<bool>();
  }
  std::string string(const char* name) const {
    const nlohmann::json& v = at(name);
    if (!v.is_string()) fail(join(path_, name), "a string", v);
    return v.get<std::string>();
  }
  template <class T>
  void object(const char* name, T& out) const {
    from_json(at(name), out, join(path_, name));
  }
  template <class T>
  void sequence(const char* name, std::vector<T>& out) const {
    const nlohmann::json& v = at(name);
    const std::string path = join(path_, name);
    if (!v.is_array()) fail(path, "an array", v);
    out.clear();
    out.resize(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) from_json(v[i], out[i], path + "[" + std::to_string(i) + "]");
  }

 private:
  const nlohmann::json& at(const char* name) const {
    const auto it = j_.find(name);
    if (it == j_.end()) fail(path_, std::string("missing field '") + name + "'");
    return *it;
  }

  const nlohmann::json& j_;
  std::string path_;
};

}  // namespace

void from_json(const nlohmann::json& j, safewalk::Vec2& out, const std::string& path) {
  const Fields f(j, path, {"x", "y"});
  out.x(f.number("x"));
  out.y(f.number("y"));
}

void from_json(const nlohmann::json& j, safewalk::Footstep& out, const std::string& path) {
  const Fields f(j, path, {"position", "theta", "side", "start_time", "duration"});
  f.object("position", out.position());
  out.theta(f.number("theta"));
  out.side(f.enumeration<safewalk::Side>("side"));
  out.start_time(f.number("start_time"));
  out.duration(f.number("duration"));
}

void from_json(const nlohmann::json& j, safewalk::Person& out, const std::string& path) {
  const Fields f(j, path, {"id", "position", "velocity", "radius"});
  out.id(f.integer<std::uint32_t>("id"));
  f.object("position", out.position());
  f.object("velocity", out.velocity());
  out.radius(f.number("radius"));
}

void from_json(const nlohmann::json& j, safewalk::PlanSample& out, const std::string& path) {
  const Fields f(j, path, {"time", "com", "com_velocity", "com_acceleration", "cop", "jerk"});
  out.time(f.number("time"));
  f.object("com", out.com());
  f.object("com_velocity", out.com_velocity());
  f.object("com_acceleration", out.com_acceleration());
  f.object("cop", out.cop());
  f.object("jerk", out.jerk());
}

void from_json(const nlohmann::json& j, safewalk::SolveStats& out, const std::string& path) {
  const Fields f(j, path,
                 {"solve_ms", "iterations", "active_set_changes", "levels", "solves", "iterations_max",
                  "active_set_changes_max"});
  out.solve_ms(f.number("solve_ms"));
  out.iterations(f.integer<std::uint32_t>("iterations"));
  out.active_set_changes(f.integer<std::uint32_t>("active_set_changes"));
  out.levels(f.integer<std::uint32_t>("levels"));
  out.solves(f.integer<std::uint32_t>("solves"));
  out.iterations_max(f.integer<std::uint32_t>("iterations_max"));
  out.active_set_changes_max(f.integer<std::uint32_t>("active_set_changes_max"));
}

void from_json(const nlohmann::json& j, safewalk::SqpStats& out, const std::string& path) {
  const Fields f(j, path,
                 {"method", "newton_iterations", "first_feasible_iteration", "relaxed", "factorizations",
                  "factorization_lower_bound", "termination", "qp_ms", "total_ms"});
  out.method(f.string("method"));
  out.newton_iterations(f.integer<std::uint32_t>("newton_iterations"));
  out.first_feasible_iteration(f.integer<std::int32_t>("first_feasible_iteration"));
  out.relaxed(f.boolean("relaxed"));
  out.factorizations(f.integer<std::uint32_t>("factorizations"));
  out.factorization_lower_bound(f.integer<std::uint32_t>("factorization_lower_bound"));
  out.termination(f.string("termination"));
  out.qp_ms(f.number("qp_ms"));
  out.total_ms(f.number("total_ms"));
}

void from_json(const nlohmann::json& j, safewalk::RobotState& out, const std::string& path) {
  const Fields f(j, path,
                 {"robot_id", "seq", "stamp", "com", "com_velocity", "com_acceleration", "support", "step_elapsed"});
  out.robot_id(f.string("robot_id"));
  out.seq(f.integer<std::uint64_t>("seq"));
  out.stamp(f.number("stamp"));
  f.object("com", out.com());
  f.object("com_velocity", out.com_velocity());
  f.object("com_acceleration", out.com_acceleration());
  f.object("support", out.support());
  out.step_elapsed(f.number("step_elapsed"));
}

void from_json(const nlohmann::json& j, safewalk::CrowdObservation& out, const std::string& path) {
  const Fields f(j, path,
                 {"robot_id", "seq", "stamp", "position_uncertainty", "velocity_uncertainty", "people"});
  out.robot_id(f.string("robot_id"));
  out.seq(f.integer<std::uint64_t>("seq"));
  out.stamp(f.number("stamp"));
  out.position_uncertainty(f.number("position_uncertainty"));
  out.velocity_uncertainty(f.number("velocity_uncertainty"));
  f.sequence("people", out.people());
}

void from_json(const nlohmann::json& j, safewalk::WalkGoal& out, const std::string& path) {
  const Fields f(j, path, {"robot_id", "seq", "mode", "velocity", "position", "max_speed"});
  out.robot_id(f.string("robot_id"));
  out.seq(f.integer<std::uint64_t>("seq"));
  out.mode(f.enumeration<safewalk::GoalMode>("mode"));
  f.object("velocity", out.velocity());
  f.object("position", out.position());
  out.max_speed(f.number("max_speed"));
}

void from_json(const nlohmann::json& j, safewalk::WalkPlan& out, const std::string& path) {
  const Fields f(j, path,
                 {"robot_id", "seq", "state_seq", "stamp", "status", "message", "collision_delay",
                  "collision_velocity_robot", "collision_velocity_person", "wire_version", "strategy", "tau",
                  "obstacle_clearance", "samples", "footsteps", "stats", "goal_seq", "goal_fate",
                  "goal_message", "stop_samples", "stop_footsteps", "sqp"});
  out.robot_id(f.string("robot_id"));
  out.seq(f.integer<std::uint64_t>("seq"));
  out.state_seq(f.integer<std::uint64_t>("state_seq"));
  out.stamp(f.number("stamp"));
  out.status(f.enumeration<safewalk::PlanStatus>("status"));
  out.message(f.string("message"));
  out.collision_delay(f.integer<std::int32_t>("collision_delay"));
  out.collision_velocity_robot(f.number("collision_velocity_robot"));
  out.collision_velocity_person(f.number("collision_velocity_person"));
  out.wire_version(f.integer<std::uint32_t>("wire_version"));
  out.strategy(f.string("strategy"));
  out.tau(f.number("tau"));
  out.obstacle_clearance(f.number("obstacle_clearance"));
  f.sequence("samples", out.samples());
  f.sequence("footsteps", out.footsteps());
  f.object("stats", out.stats());
  out.goal_seq(f.integer<std::uint64_t>("goal_seq"));
  out.goal_fate(f.enumeration<safewalk::GoalFate>("goal_fate"));
  out.goal_message(f.string("goal_message"));
  f.sequence("stop_samples", out.stop_samples());
  f.sequence("stop_footsteps", out.stop_footsteps());
  f.object("sqp", out.sqp());
}

void from_json(const nlohmann::json& j, safewalk::ServerDiagnostics& out, const std::string& path) {
  const Fields f(j, path,
                 {"robot_id", "seq", "version", "wire_version", "strategy", "uptime", "plans", "states",
                  "states_refused", "goals", "goals_refused", "crowds", "crowds_refused", "inputs_skipped",
                  "solver_failures", "window", "window_plans", "solve_ms_p50", "solve_ms_p99", "solve_ms_max",
                  "last_status", "last_message", "states_skipped", "second_writer_samples", "sessions"});
  out.robot_id(f.string("robot_id"));
  out.seq(f.integer<std::uint64_t>("seq"));
  out.version(f.string("version"));
  out.wire_version(f.integer<std::uint32_t>("wire_version"));
  out.strategy(f.string("strategy"));
  out.uptime(f.number("uptime"));
  out.plans(f.integer<std::uint64_t>("plans"));
  out.states(f.integer<std::uint64_t>("states"));
  out.states_refused(f.integer<std::uint64_t>("states_refused"));
  out.goals(f.integer<std::uint64_t>("goals"));
  out.goals_refused(f.integer<std::uint64_t>("goals_refused"));
  out.crowds(f.integer<std::uint64_t>("crowds"));
  out.crowds_refused(f.integer<std::uint64_t>("crowds_refused"));
  out.inputs_skipped(f.integer<std::uint64_t>("inputs_skipped"));
  out.solver_failures(f.integer<std::uint64_t>("solver_failures"));
  out.window(f.number("window"));
  out.window_plans(f.integer<std::uint32_t>("window_plans"));
  out.solve_ms_p50(f.number("solve_ms_p50"));
  out.solve_ms_p99(f.number("solve_ms_p99"));
  out.solve_ms_max(f.number("solve_ms_max"));
  out.last_status(f.enumeration<safewalk::PlanStatus>("last_status"));
  out.last_message(f.string("last_message"));
  out.states_skipped(f.integer<std::uint64_t>("states_skipped"));
  out.second_writer_samples(f.integer<std::uint64_t>("second_writer_samples"));
  out.sessions(f.integer<std::uint64_t>("sessions"));
}

}  // namespace safewalk::client
