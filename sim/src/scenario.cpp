#include "safewalk/sim/scenario.hpp"

#include "safewalk/yaml/reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

namespace safewalk::sim {

namespace {

constexpr std::uint64_t kMaxPersons = 100000;  // generated people of one scenario
constexpr std::uint64_t kMaxSeed = std::numeric_limits<std::uint64_t>::max();
constexpr std::uint64_t kMaxPersonId = std::numeric_limits<std::uint32_t>::max();

constexpr yaml::Name<planner::GoalMode> kGoalModes[] = {
    {planner::GoalMode::Velocity, "velocity"},
    {planner::GoalMode::Position, "position"},
    {planner::GoalMode::Stop, "stop"},
};
constexpr yaml::Name<planner::Side> kSides[] = {
    {planner::Side::Left, "left"},
    {planner::Side::Right, "right"},
};

constexpr yaml::Name<Occlusion> kOcclusions[] = {
    {Occlusion::None, "none"},
    {Occlusion::People, "people"},
    {Occlusion::Walls, "walls"},
    {Occlusion::All, "all"},
};

Vec2 vec2(const yaml::Map& m, const char* key) {
  const auto v = m.numbers<2>(key);
  return Vec2(v[0], v[1]);
}

// A goal; timed goals (goals: [...]) also give their time t in s.
planner::WalkGoal parse_goal(const yaml::Map& node, double* time) {
  if (time) {
    if (!node.has("t")) node.fail("t", "expected a time (s)");
    *time = node.number("t", yaml::finite());
    if (*time < 0.0) node.fail("t", "expected a time >= 0");
  }
  planner::WalkGoal goal;
  goal.mode = node.choice("mode", kGoalModes);
  // Every mode may carry the keys of the others (they are not read then).
  node.allow("velocity");
  node.allow("position");
  node.allow("max_speed");
  if (goal.mode == planner::GoalMode::Velocity) {
    if (!node.has("velocity")) node.fail("velocity", "a velocity goal needs [vx, vy] (m/s)");
    goal.velocity = vec2(node, "velocity");
  } else if (goal.mode == planner::GoalMode::Position) {
    if (!node.has("position")) node.fail("position", "a position goal needs [x, y] (m)");
    goal.position = vec2(node, "position");
    goal.max_speed = node.number("max_speed", yaml::finite(), 0.0);
  }
  return goal;
}

Footstep parse_support(const yaml::Map& node, Footstep support) {
  support.position.x() = node.number("x", yaml::finite(), support.position.x());
  support.position.y() = node.number("y", yaml::finite(), support.position.y());
  support.theta = node.number("theta", yaml::finite(), support.theta);
  support.side = node.choice("side", kSides, support.side);
  return support;
}

// crowd: model and its parameters (CrowdModelParams).
void read_crowd_model(const yaml::Map& node, CrowdModelParams& m) {
  const std::string name = node.text("model", to_string(m.kind));
  const auto kind = parse_crowd_model(name);
  if (!kind) node.fail("model", "expected one of: inattentive, social_force, orca");
  m.kind = *kind;
  constexpr double kMaxSubstep = 1.0;  // s
  m.max_speed_factor = node.number("max_speed_factor", yaml::above(0.0), m.max_speed_factor);
  m.standing_max_speed = node.number("standing_max_speed", yaml::at_least(0.0, "m/s"), m.standing_max_speed);
  if (const auto f = node.optional_map("social_force")) {
    SocialForceParams& p = m.social_force;
    p.relaxation_time = f->number("relaxation_time", yaml::above(0.0, "s"), p.relaxation_time);
    p.strength = f->number("strength", yaml::at_least(0.0, "m/s^2"), p.strength);
    p.range = f->number("range", yaml::above(0.0, "m"), p.range);
    p.wall_strength = f->number("wall_strength", yaml::at_least(0.0, "m/s^2"), p.wall_strength);
    p.wall_range = f->number("wall_range", yaml::above(0.0, "m"), p.wall_range);
    p.body_stiffness = f->number("body_stiffness", yaml::at_least(0.0, "1/s^2"), p.body_stiffness);
    p.friction = f->number("friction", yaml::at_least(0.0, "1/(m s)"), p.friction);
    p.anisotropy = f->number("anisotropy", yaml::closed(0.0, 1.0), p.anisotropy);
    p.group_attraction = f->number("group_attraction", yaml::at_least(0.0, "m/s^2"), p.group_attraction);
    p.group_threshold = f->number("group_threshold", yaml::at_least(0.0, "m"), p.group_threshold);
    p.wall_cutoff = f->number("wall_cutoff", yaml::above(0.0, "m"), p.wall_cutoff);
    p.substep = f->number("substep", yaml::open_closed(0.0, kMaxSubstep, "s"), p.substep);
  }
  if (const auto o = node.optional_map("orca")) {
    OrcaParams& p = m.orca;
    p.time_horizon = o->number("time_horizon", yaml::above(0.0, "s"), p.time_horizon);
    p.wall_time_horizon = o->number("wall_time_horizon", yaml::above(0.0, "s"), p.wall_time_horizon);
    p.robot_responsibility = o->number("robot_responsibility", yaml::closed(0.5, 1.0), p.robot_responsibility);
    p.wall_cutoff = o->number("wall_cutoff", yaml::above(0.0, "m"), p.wall_cutoff);
    p.substep = o->number("substep", yaml::open_closed(0.0, kMaxSubstep, "s"), p.substep);
  }
}

// generator: groups and standing people (CrowdMixParams).
void parse_crowd_mix(const yaml::Map& g, CrowdMixParams& mix) {
  if (const auto sizes = g.optional_list("group_sizes")) {
    if (sizes->size() == 0) sizes->fail("expected weights of units of 1, 2, 3, ... people");
    mix.group_size_weights.clear();
    double total = 0.0;
    for (std::size_t i = 0; i < sizes->size(); ++i) {
      mix.group_size_weights.push_back(sizes->number(i, yaml::at_least(0.0)));
      total += mix.group_size_weights.back();
    }
    if (!(total > 0.0)) sizes->fail("expected at least one weight > 0");
  }
  mix.group_spacing = g.number("group_spacing", yaml::above(0.0, "m"), mix.group_spacing);
  mix.standing_fraction = g.number("standing_fraction", yaml::closed(0.0, 1.0), mix.standing_fraction);
}

void parse_crowd(const yaml::Map& node, Scenario& s) {
  read_crowd_model(node, s.crowd_model);
  if (const auto people = node.optional_list("people")) {
    std::set<std::uint32_t> ids;
    for (std::size_t i = 0; i < people->size(); ++i) {
      const yaml::Map p = people->map(i);
      Person person;
      person.id = static_cast<std::uint32_t>(p.count("id", kMaxPersonId, i + 1));
      if (!ids.insert(person.id).second) p.fail("id", "duplicate person id");
      if (!p.has("position")) p.fail("position", "expected [x, y] (m)");
      person.position = vec2(p, "position");
      person.velocity = p.has("velocity") ? vec2(p, "velocity") : Vec2::Zero();
      // Not positive: the robot configuration's D_person is used.
      person.radius = p.number("radius", yaml::finite(), 0.0);
      s.people.push_back(person);
      s.people_groups.push_back(static_cast<std::uint32_t>(p.count("group", kMaxPersonId, 0)));
    }
  }
  if (const auto g = node.optional_map("generator")) {
    CrowdGeneratorParams params;
    const Vec2 c = s.start_com.position;
    params.area = {c.x() + 2.0, c.y() - 4.0, c.x() + 12.0, c.y() + 4.0};  // 10 x 8 m ahead
    params.robot_position = c;
    if (!g->has("persons")) g->fail("persons", "expected the number of people");
    params.persons = static_cast<int>(g->count("persons", kMaxPersons));
    params.speed = g->number("speed", yaml::finite(), params.speed);
    if (const auto a = g->optional_list("area")) {
      if (a->size() != params.area.size()) a->fail("expected [xmin, ymin, xmax, ymax] (m)");
      for (std::size_t i = 0; i < params.area.size(); ++i) params.area[i] = a->number(i);
      if (!(params.area[2] > params.area[0]) || !(params.area[3] > params.area[1]))
        a->fail("expected xmin < xmax and ymin < ymax");
    }
    params.lateral_std = g->number("lateral_std", yaml::finite(), params.lateral_std);
    if (params.lateral_std < 0.0) g->fail("lateral_std", "expected >= 0");
    params.radius = g->number("radius", yaml::finite(), params.radius);
    if (params.radius <= 0.0) g->fail("radius", "expected > 0");
    params.seed = g->count("seed", kMaxSeed, s.seed);
    parse_crowd_mix(*g, params.mix);
    s.generator = params;
  }
}

// The sensor model's keys of `perception:` (perception.hpp), limits in its constants.
void parse_sensor(const yaml::Map& p, SensorModel& m) {
  m.position_noise = p.number("position_noise", yaml::closed(0.0, kMaxPerceptionNoise, "m"), m.position_noise);
  m.velocity_noise = p.number("velocity_noise", yaml::closed(0.0, kMaxPerceptionNoise, "m/s"), m.velocity_noise);
  m.miss_probability = p.number("miss_probability", yaml::closed(0.0, 1.0), m.miss_probability);
  m.miss_periods = static_cast<int>(p.count("miss_periods", kMaxMissPeriods, static_cast<std::uint64_t>(m.miss_periods)));
  if (m.miss_periods < 1) p.fail("miss_periods", "expected an integer >= 1");
  m.latency = p.number("latency", yaml::closed(0.0, kMaxPerceptionLatency, "s"), m.latency);
  m.occlusion = p.choice("occlusion", kOcclusions, m.occlusion);
  m.occlusion_rays =
      static_cast<int>(p.count("occlusion_rays", kMaxOcclusionRays, static_cast<std::uint64_t>(m.occlusion_rays)));
  if (m.occlusion_rays < 1) p.fail("occlusion_rays", "expected an integer >= 1");
  m.occlusion_fraction = p.number("occlusion_fraction", yaml::open_closed(0.0, 1.0), m.occlusion_fraction);
}

Scenario parse(const yaml::Document& doc, const std::string& origin) {
  const yaml::Map root = doc.root();
  Scenario s;
  s.file = origin;
  s.name = root.text("name", s.name);
  s.duration = root.number("duration", yaml::finite(), s.duration);
  if (s.duration <= 0.0) root.fail("duration", "expected a duration > 0 (s)");
  s.seed = root.count("seed", kMaxSeed, s.seed);

  if (const auto robot = root.optional_map("robot")) {
    if (robot->has("com")) s.start_com.position = vec2(*robot, "com");
    if (const auto support = robot->optional_map("support")) s.start_support = parse_support(*support, s.start_support);
    s.start_step_elapsed = robot->number("step_elapsed", yaml::finite(), 0.0);
    if (s.start_step_elapsed < 0.0) robot->fail("step_elapsed", "expected >= 0 (s)");
  }

  const bool one_goal = root.has("goal");
  if (one_goal && root.has("goals")) root.fail("give either 'goal' or 'goals', not both");
  if (one_goal) {
    s.goals.push_back({0.0, parse_goal(root.map("goal"), nullptr)});
  } else if (const auto goals = root.optional_list("goals")) {
    if (goals->size() == 0) goals->fail("expected a list of timed goals");
    for (std::size_t i = 0; i < goals->size(); ++i) {
      TimedGoal timed;
      const yaml::Map g = goals->map(i);
      timed.goal = parse_goal(g, &timed.time);
      // Strictly: of two goals at the same time only the later would count.
      if (!s.goals.empty() && !(timed.time > s.goals.back().time))
        g.fail("t", "expected times in increasing order (each later than the one before)");
      s.goals.push_back(timed);
    }
  } else {
    s.goals = make_walk_scenario(Vec2(0.5, 0.0), s.duration).goals;  // thesis table 8.2
  }

  s.map = root.text("map", s.map);
  s.map_sha256 = root.text("map_sha256", s.map_sha256);
  if (!s.map_sha256.empty()) {
    if (!obstacles::is_sha256_hex(s.map_sha256))
      root.fail("map_sha256", "expected the map's SHA-256 (64 lower-case hex digits, as safewalk-mapgen prints it)");
    if (s.map.empty()) root.fail("map_sha256", "pins a map but the scenario names no 'map'");
  }
  if (const auto crowd = root.optional_map("crowd")) parse_crowd(*crowd, s);

  if (const auto p = root.optional_map("perception")) {
    s.perception.range = p->number("range", yaml::finite(), s.perception.range);
    if (s.perception.range <= 0.0) p->fail("range", "expected > 0 (m)");
    s.perception.position_uncertainty =
        p->number("position_uncertainty", yaml::finite(), s.perception.position_uncertainty);
    s.perception.velocity_uncertainty =
        p->number("velocity_uncertainty", yaml::finite(), s.perception.velocity_uncertainty);
    parse_sensor(*p, s.perception.sensor);
  }
  doc.finish();
  return s;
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
  try {
    return parse(yaml::Document(yaml_text, origin), origin);
  } catch (const yaml::Error& e) {
    throw ScenarioError(e.what());
  }
}

Scenario load_scenario(const std::string& path) {
  try {
    return parse(yaml::Document::load(path, path), path);
  } catch (const yaml::Error& e) {
    throw ScenarioError(e.what());
  }
}

std::vector<Person> initial_crowd(const Scenario& s, std::vector<std::uint32_t>* groups) {
  std::vector<Person> people = s.people;
  if (groups) {
    *groups = s.people_groups;
    groups->resize(people.size(), 0);
  }
  if (s.generator) {
    std::uint32_t next_id = 1;
    for (const auto& p : people) next_id = std::max(next_id, p.id + 1);
    std::uint32_t next_group = 1;
    for (std::uint32_t g : s.people_groups) next_group = std::max(next_group, g + 1);
    try {
      std::vector<std::uint32_t> generated_groups;
      auto generated = generate_crowd(*s.generator, next_id, &generated_groups, next_group);
      people.insert(people.end(), generated.begin(), generated.end());
      if (groups) groups->insert(groups->end(), generated_groups.begin(), generated_groups.end());
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(scenario_origin(s) + ": " + e.what());
    }
  }
  return people;
}

std::string scenario_origin(const Scenario& s) { return s.file.empty() ? s.name : s.file; }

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
  options.sha256 = s.map_sha256;
  try {
    return obstacles::load_map(path, options);
  } catch (const obstacles::MapError& e) {
    throw ScenarioError(scenario_origin(s) + ": key 'map': " + e.what());
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(scenario_origin(s) + ": key 'map': map '" + path + "': " + e.what());
  }
}

}  // namespace safewalk::sim
