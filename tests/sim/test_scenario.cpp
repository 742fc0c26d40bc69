// Scenario files: the shipped ones load; malformed ones are refused with the
// file, the key and the value in the message.
#include "safewalk/sim/scenario.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace safewalk::sim;
using safewalk::planner::GoalMode;

namespace {

std::string scenario_path(const std::string& name) {
  return std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/" + name;
}

// The message of the ScenarioError thrown by parsing `yaml` ("" if none).
std::string error_of(const std::string& yaml) {
  try {
    (void)parse_scenario(yaml, "test.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Scenario, ShippedScenariosLoadAndStart) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(scenario_path(""))) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    const Scenario s = load_scenario(entry.path().string());
    EXPECT_NO_THROW(World(s, safewalk::planner::PlannerConfig{})) << entry.path();
  }
  EXPECT_GE(count, 4);
}

TEST(Scenario, DemoAndCrowdContents) {
  const Scenario demo = load_scenario(scenario_path("demo.yaml"));
  EXPECT_EQ(demo.name, "demo");
  EXPECT_DOUBLE_EQ(demo.duration, 20.0);
  ASSERT_EQ(demo.goals.size(), 1u);
  EXPECT_EQ(demo.goals[0].goal.mode, GoalMode::Velocity);
  EXPECT_DOUBLE_EQ(demo.goals[0].goal.velocity.x(), 0.3);
  EXPECT_EQ(demo.start_support.side, safewalk::planner::Side::Left);
  EXPECT_DOUBLE_EQ(demo.start_support.position.y(), 0.05);
  EXPECT_TRUE(initial_crowd(demo).empty());

  const Scenario crowd = load_scenario(scenario_path("crowd.yaml"));
  ASSERT_TRUE(crowd.generator.has_value());
  const auto people = initial_crowd(crowd);
  ASSERT_EQ(people.size(), 16u);
  for (const auto& p : people) EXPECT_DOUBLE_EQ(p.velocity.x(), -0.5);

  const Scenario goal = load_scenario(scenario_path("goal_5m.yaml"));
  EXPECT_EQ(goal.goals[0].goal.mode, GoalMode::Position);
  EXPECT_DOUBLE_EQ(goal.goals[0].goal.position.x(), 5.0);
}

TEST(Scenario, TimedGoalsAndExplicitPeople) {
  const Scenario s = parse_scenario(R"(
goals:
  - {t: 0, mode: velocity, velocity: [0.3, 0]}
  - {t: 5, mode: stop}
crowd:
  people:
    - {id: 4, position: [5, 0], velocity: [-1, 0], radius: 0.4}
  generator: {persons: 3, seed: 2}
)", "inline");
  ASSERT_EQ(s.goals.size(), 2u);
  EXPECT_EQ(s.goals[1].goal.mode, GoalMode::Stop);
  EXPECT_DOUBLE_EQ(s.goals[1].time, 5.0);
  const auto people = initial_crowd(s);
  ASSERT_EQ(people.size(), 4u);
  EXPECT_EQ(people[0].id, 4u);
  EXPECT_EQ(people[1].id, 5u);  // generated ids continue after the explicit ones
}

TEST(Scenario, ErrorsNameFileKeyAndValue) {
  EXPECT_EQ(error_of("duration: -3"), "test.yaml: key 'duration': expected a duration > 0 (s), got '-3' (line 1)");
  const std::string mode = error_of("goal: {mode: run}");
  EXPECT_NE(mode.find("test.yaml"), std::string::npos) << mode;
  EXPECT_NE(mode.find("goal.mode"), std::string::npos) << mode;
  EXPECT_NE(mode.find("'run'"), std::string::npos) << mode;
  const std::string typo = error_of("crwd: {}");
  EXPECT_NE(typo.find("unknown key 'crwd'"), std::string::npos) << typo;
  const std::string vec = error_of("robot: {com: [0, zero]}");
  EXPECT_NE(vec.find("robot.com[1]"), std::string::npos) << vec;
  EXPECT_NE(vec.find("'zero'"), std::string::npos) << vec;
  const std::string side = error_of("robot: {support: {side: middle}}");
  EXPECT_NE(side.find("robot.support.side"), std::string::npos) << side;
  const std::string area = error_of("crowd: {generator: {persons: 3, area: [5, 0, 1, 2]}}");
  EXPECT_NE(area.find("crowd.generator.area"), std::string::npos) << area;
  const std::string persons = error_of("crowd: {generator: {persons: -2}}");
  EXPECT_NE(persons.find("crowd.generator.persons"), std::string::npos) << persons;
  const std::string dup = error_of("crowd: {people: [{id: 1, position: [1, 1]}, {id: 1, position: [2, 2]}]}");
  EXPECT_NE(dup.find("duplicate person id"), std::string::npos) << dup;
  EXPECT_NE(error_of("goal: {mode: position}").find("goal.position"), std::string::npos);
  EXPECT_NE(error_of("goal: [1, 2").find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of("goal: {mode: stop}\ngoals: [{t: 0, mode: stop}]").find("either"), std::string::npos);
}

TEST(Scenario, MissingFileIsNamed) {
  try {
    (void)load_scenario("/nonexistent/where.yaml");
    FAIL() << "no exception";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/where.yaml"), std::string::npos);
  }
}

TEST(Scenario, StartStateOutsideTheFootIsRefused) {
  // CoM at rest 0.1 m to the right of a left foot at y = 0.05: CoP outside (7.11a).
  const Scenario s = parse_scenario("robot: {com: [0.0, -0.05]}", "start.yaml");
  try {
    World world(s, safewalk::planner::PlannerConfig{});
    FAIL() << "no exception";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("start.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("7.11a"), std::string::npos) << what;
  }
}

TEST(Scenario, TimedGoalsAtTheSameTimeAreRefused) {
  EXPECT_NE(error_of("goals:\n  - {t: 0, mode: stop}\n  - {t: 0, mode: stop}\n").find("key 'goals[1].t': expected times "
                                                                                      "in increasing order"),
            std::string::npos);
}

// map_sha256 pins the scenario's map: the shipped map with its own digest
// loads, another digest is refused naming both, a malformed or orphan pin is
// refused when the scenario is read.
TEST(Scenario, APinnedMapMustHaveItsDigest) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(SAFEWALK_BINARY_DIR) / "test_scenario_pin" / std::to_string(::getpid());
  fs::create_directories(dir);
  const std::string map = safewalk::obstacles::resolve_map_path("corridor");
  const std::string digest = safewalk::obstacles::file_sha256(map);
  const auto write = [&](const std::string& sha) {
    const std::string path = (dir / "pinned.yaml").string();
    std::ofstream(path) << "map: corridor\nmap_sha256: " << sha << "\n";
    return load_scenario(path);
  };
  const safewalk::planner::RobotParams robot;
  const Scenario good = write(digest);
  EXPECT_EQ(good.map_sha256, digest);
  EXPECT_NE(load_scenario_map(good, robot), nullptr);
  const std::string other(64, 'a');
  try {
    (void)load_scenario_map(write(other), robot);
    FAIL() << "another digest loaded";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "pinned.yaml").string() + ": key 'map': map '" + map + "': sha256 " +
                                         digest + " is not the pinned " + other);
  }
  EXPECT_NE(error_of("map: corridor\nmap_sha256: abc\n").find("key 'map_sha256': expected the map's SHA-256"),
            std::string::npos);
  EXPECT_NE(error_of("map_sha256: " + digest + "\n").find("pins a map but the scenario names no 'map'"),
            std::string::npos);
}
