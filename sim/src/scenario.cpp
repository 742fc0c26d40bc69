#include "safewalk/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace safewalk::sim {

namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  YAML::Emitter out;
  out << YAML::Flow << node;
  return "'" + std::string(out.c_str()) + "'";
}

// Reads typed values out of a YAML tree; errors name origin, key and value.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what,
                         const YAML::Node& value) const {
    throw ScenarioError(origin_ + ": key '" + key + "': " + what + ", got " + describe(value));
  }

  void expect_map(const YAML::Node& node, const std::string& key) const {
    if (!node.IsMap()) fail(key, "expected a mapping", node);
  }

  // Unknown keys are errors: a misspelt key would otherwise be silently ignored.
  void allowed_keys(const YAML::Node& node, const std::string& key,
                    std::initializer_list<const char*> names) const {
    for (const auto& item : node) {
      const std::string name = item.first.as<std::string>();
      if (std::none_of(names.begin(), names.end(), [&](const char* n) { return name == n; })) {
        std::string list;
        for (const char* n : names) list += std::string(list.empty() ? "" : ", ") + n;
        throw ScenarioError(origin_ + ": unknown key '" + join(key, name) + "' (expected one of: " +
                            list + ")");
      }
    }
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a number", node);
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) fail(key, "expected a finite number", node);
      return v;
    } catch (const YAML::Exception&) {
      fail(key, "expected a number", node);
    }
  }

  double number_or(const YAML::Node& parent, const std::string& parent_key, const char* name,
                   double fallback) const {
    const YAML::Node n = parent[name];
    return n.IsDefined() && !n.IsNull() ? number(n, join(parent_key, name)) : fallback;
  }

  std::uint64_t unsigned_integer(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a non-negative integer", node);
    try {
      if (!node.Scalar().empty() && node.Scalar()[0] == '-')
        fail(key, "expected a non-negative integer", node);
      return node.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a non-negative integer", node);
    }
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a string", node);
    return node.Scalar();
  }

  Vec2 vec2(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 2) fail(key, "expected [x, y] (2 numbers)", node);
    return Vec2(number(node[0], key + "[0]"), number(node[1], key + "[1]"));
  }

  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }
  const std::string& origin() const { return origin_; }

 private:
  std::string origin_;
};

planner::WalkGoal parse_goal(const Reader& r, const YAML::Node& node, const std::string& key,
                             bool timed, double* time) {
  r.expect_map(node, key);
  if (timed)
    r.allowed_keys(node, key, {"t", "mode", "velocity", "position", "max_speed"});
  else
    r.allowed_keys(node, key, {"mode", "velocity", "position", "max_speed"});
  if (timed) {
    if (!node["t"].IsDefined()) r.fail(Reader::join(key, "t"), "expected a time (s)", node["t"]);
    *time = r.number(node["t"], Reader::join(key, "t"));
    if (*time < 0.0) r.fail(Reader::join(key, "t"), "expected a time >= 0", node["t"]);
  }
  planner::WalkGoal goal;
  const std::string mode_key = Reader::join(key, "mode");
  const std::string mode = node["mode"].IsDefined() ? r.text(node["mode"], mode_key) : "";
  if (mode == "velocity") {
    goal.mode = planner::GoalMode::Velocity;
    if (!node["velocity"].IsDefined())
      r.fail(Reader::join(key, "velocity"), "a velocity goal needs [vx, vy] (m/s)", node["velocity"]);
    goal.velocity = r.vec2(node["velocity"], Reader::join(key, "velocity"));
  } else if (mode == "position") {
    goal.mode = planner::GoalMode::Position;
    if (!node["position"].IsDefined())
      r.fail(Reader::join(key, "position"), "a position goal needs [x, y] (m)", node["position"]);
    goal.position = r.vec2(node["position"], Reader::join(key, "position"));
    goal.max_speed = r.number_or(node, key, "max_speed", 0.0);
  } else if (mode == "stop") {
    goal.mode = planner::GoalMode::Stop;
  } else {
    r.fail(mode_key, "expected velocity, position or stop", node["mode"]);
  }
  return goal;
}

Footstep parse_support(const Reader& r, const YAML::Node& node, const std::string& key,
                       Footstep support) {
  r.expect_map(node, key);
  r.allowed_keys(node, key, {"x", "y", "theta", "side"});
  support.position.x() = r.number_or(node, key, "x", support.position.x());
  support.position.y() = r.number_or(node, key, "y", support.position.y());
  support.theta = r.number_or(node, key, "theta", support.theta);
  if (node["side"].IsDefined()) {
    const std::string side = r.text(node["side"], Reader::join(key, "side"));
    if (side == "left")
      support.side = planner::Side::Left;
    else if (side == "right")
      support.side = planner::Side::Right;
    else
      r.fail(Reader::join(key, "side"), "expected left or right", node["side"]);
  }
  return support;
}

void parse_crowd(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.expect_map(node, "crowd");
  r.allowed_keys(node, "crowd", {"people", "generator"});
  if (const YAML::Node people = node["people"]; people.IsDefined() && !people.IsNull()) {
    if (!people.IsSequence()) r.fail("crowd.people", "expected a list of people", people);
    std::set<std::uint32_t> ids;
    for (std::size_t i = 0; i < people.size(); ++i) {
      const std::string key = "crowd.people[" + std::to_string(i) + "]";
      const YAML::Node p = people[i];
      r.expect_map(p, key);
      r.allowed_keys(p, key, {"id", "position", "velocity", "radius"});
      Person person;
      person.id = p["id"].IsDefined()
                      ? static_cast<std::uint32_t>(r.unsigned_integer(p["id"], key + ".id"))
                      : static_cast<std::uint32_t>(i + 1);
      if (!ids.insert(person.id).second) r.fail(key + ".id", "duplicate person id", p["id"]);
      if (!p["position"].IsDefined()) r.fail(key + ".position", "expected [x, y] (m)", p["position"]);
      person.position = r.vec2(p["position"], key + ".position");
      person.velocity = p["velocity"].IsDefined() ? r.vec2(p["velocity"], key + ".velocity")
                                                  : Vec2::Zero();
      // Not positive: the robot configuration's D_person is used.
      person.radius = r.number_or(p, key, "radius", 0.0);
      s.people.push_back(person);
    }
  }
  if (const YAML::Node g = node["generator"]; g.IsDefined() && !g.IsNull()) {
    const std::string key = "crowd.generator";
    r.expect_map(g, key);
    r.allowed_keys(g, key, {"persons", "speed", "area", "lateral_std", "radius", "seed"});
    CrowdGeneratorParams params;
    const Vec2 c = s.start_com.position;
    params.area = {c.x() + 2.0, c.y() - 4.0, c.x() + 12.0, c.y() + 4.0};  // 10 x 8 m ahead
    params.robot_position = c;
    if (!g["persons"].IsDefined()) r.fail(key + ".persons", "expected the number of people", g["persons"]);
    const std::uint64_t persons = r.unsigned_integer(g["persons"], key + ".persons");
    if (persons > 100000) r.fail(key + ".persons", "expected at most 100000", g["persons"]);
    params.persons = static_cast<int>(persons);
    params.speed = r.number_or(g, key, "speed", params.speed);
    if (const YAML::Node a = g["area"]; a.IsDefined()) {
      if (!a.IsSequence() || a.size() != 4)
        r.fail(key + ".area", "expected [xmin, ymin, xmax, ymax] (m)", a);
      for (std::size_t i = 0; i < 4; ++i)
        params.area[i] = r.number(a[i], key + ".area[" + std::to_string(i) + "]");
      if (!(params.area[2] > params.area[0]) || !(params.area[3] > params.area[1]))
        r.fail(key + ".area", "expected xmin < xmax and ymin < ymax", a);
    }
    params.lateral_std = r.number_or(g, key, "lateral_std", params.lateral_std);
    if (params.lateral_std < 0.0) r.fail(key + ".lateral_std", "expected >= 0", g["lateral_std"]);
    params.radius = r.number_or(g, key, "radius", params.radius);
    if (params.radius <= 0.0) r.fail(key + ".radius", "expected > 0", g["radius"]);
    params.seed = g["seed"].IsDefined() ? r.unsigned_integer(g["seed"], key + ".seed") : s.seed;
    s.generator = params;
  }
}

}  // namespace

Scenario make_walk_scenario(const Vec2& velocity, double duration) {
  Scenario s;
  s.name = "walk";
  s.duration = duration;
  TimedGoal goal;
  goal.goal.mode = planner::GoalMode::Velocity;
  goal.goal.velocity = velocity;
  s.goals.push_back(goal);
  return s;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& origin) {
  const Reader r(origin);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(origin + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw ScenarioError(origin + ": expected a mapping at the top level");
  r.allowed_keys(root, "", {"name", "duration", "seed", "robot", "goal", "goals", "map", "crowd",
                            "perception"});
  Scenario s;
  s.file = origin;
  if (root["name"].IsDefined()) s.name = r.text(root["name"], "name");
  s.duration = r.number_or(root, "", "duration", s.duration);
  if (s.duration <= 0.0) r.fail("duration", "expected a duration > 0 (s)", root["duration"]);
  if (root["seed"].IsDefined()) s.seed = r.unsigned_integer(root["seed"], "seed");

  if (const YAML::Node robot = root["robot"]; robot.IsDefined()) {
    r.expect_map(robot, "robot");
    r.allowed_keys(robot, "robot", {"com", "support", "step_elapsed"});
    if (robot["com"].IsDefined()) s.start_com.position = r.vec2(robot["com"], "robot.com");
    if (robot["support"].IsDefined())
      s.start_support = parse_support(r, robot["support"], "robot.support", s.start_support);
    s.start_step_elapsed = r.number_or(robot, "robot", "step_elapsed", 0.0);
    if (s.start_step_elapsed < 0.0)
      r.fail("robot.step_elapsed", "expected >= 0 (s)", robot["step_elapsed"]);
  }

  if (root["goal"].IsDefined() && root["goals"].IsDefined())
    throw ScenarioError(origin + ": give either 'goal' or 'goals', not both");
  if (const YAML::Node goal = root["goal"]; goal.IsDefined()) {
    s.goals.push_back({0.0, parse_goal(r, goal, "goal", false, nullptr)});
  } else if (const YAML::Node goals = root["goals"]; goals.IsDefined()) {
    if (!goals.IsSequence() || goals.size() == 0) r.fail("goals", "expected a list of timed goals", goals);
    for (std::size_t i = 0; i < goals.size(); ++i) {
      TimedGoal timed;
      timed.goal = parse_goal(r, goals[i], "goals[" + std::to_string(i) + "]", true, &timed.time);
      if (!s.goals.empty() && timed.time < s.goals.back().time)
        r.fail("goals[" + std::to_string(i) + "].t", "expected times in increasing order", goals[i]["t"]);
      s.goals.push_back(timed);
    }
  } else {
    s.goals = make_walk_scenario(Vec2(0.5, 0.0), s.duration).goals;  // thesis table 8.2
  }

  if (const YAML::Node map = root["map"]; map.IsDefined() && !map.IsNull())
    s.map = r.text(map, "map");
  if (const YAML::Node crowd = root["crowd"]; crowd.IsDefined() && !crowd.IsNull())
    parse_crowd(r, crowd, s);

  if (const YAML::Node p = root["perception"]; p.IsDefined() && !p.IsNull()) {
    r.expect_map(p, "perception");
    r.allowed_keys(p, "perception", {"range", "position_uncertainty", "velocity_uncertainty"});
    s.perception.range = r.number_or(p, "perception", "range", s.perception.range);
    if (s.perception.range <= 0.0) r.fail("perception.range", "expected > 0 (m)", p["range"]);
    s.perception.position_uncertainty =
        r.number_or(p, "perception", "position_uncertainty", s.perception.position_uncertainty);
    s.perception.velocity_uncertainty =
        r.number_or(p, "perception", "velocity_uncertainty", s.perception.velocity_uncertainty);
  }
  return s;
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open the scenario file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_scenario(text.str(), path);
}

std::vector<Person> initial_crowd(const Scenario& s) {
  std::vector<Person> people = s.people;
  if (s.generator) {
    std::uint32_t next_id = 1;
    for (const auto& p : people) next_id = std::max(next_id, p.id + 1);
    try {
      auto generated = generate_crowd(*s.generator, next_id);
      people.insert(people.end(), generated.begin(), generated.end());
    } catch (const std::invalid_argument& e) {
      throw ScenarioError((s.file.empty() ? s.name : s.file) + ": " + e.what());
    }
  }
  return people;
}

namespace {

std::string scenario_origin(const Scenario& s) { return s.file.empty() ? s.name : s.file; }

}  // namespace

std::string resolve_scenario_map(const Scenario& s) {
  if (s.map.empty()) return "";
  const std::string folder =
      s.file.empty() ? std::string() : std::filesystem::path(s.file).parent_path().string();
  try {
    return obstacles::resolve_map_path(s.map, folder);
  } catch (const obstacles::MapError& e) {
    throw ScenarioError(scenario_origin(s) + ": key 'map': " + e.what());
  }
}

std::shared_ptr<const obstacles::ObstacleMap> load_scenario_map(const Scenario& s,
                                                                const planner::RobotParams& robot) {
  const std::string path = resolve_scenario_map(s);
  if (path.empty()) return nullptr;
  obstacles::MapOptions options;
  options.body_height = robot.body_height;
  try {
    return obstacles::load_map(path, options);
  } catch (const obstacles::MapError& e) {
    throw ScenarioError(scenario_origin(s) + ": key 'map': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(scenario_origin(s) + ": key 'map': map '" + path + "': " + e.what());
  }
}

}  // namespace safewalk::sim
