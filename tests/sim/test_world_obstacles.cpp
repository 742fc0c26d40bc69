// The world against a static map (no planner, scripted drivers): wall contact
// of the body cylinder is an obstacle_contact failure with the clearance
// computed by brute force; the measured clearance is logged at every step;
// a planner whose plans show no map is detected; a missing or corrupt map
// is a ScenarioError; the checker recomputes all of it from the occupancy
// sidecar and fails on tampered copies.
#include "checker_util.hpp"
#include "fake_drivers.hpp"

#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

using namespace safewalk;
using namespace safewalk::sim;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

const planner::PlannerConfig kConfig;  // obstacle_radius 0.5 m

// A wall across the way, its face towards the robot at x = face (m).
std::shared_ptr<const obstacles::ObstacleMap> wall_at(double face) {
  const std::string yaml = "resolution: 0.05\nbounds: {min: [-2, -3, -0.05], max: [8, 3, 2.5]}\n"
                           "floor: {thickness: 0.05}\nobstacles:\n  - {type: wall, from: [" +
                           std::to_string(face + 0.1) + ", -2.0], to: [" + std::to_string(face + 0.1) +
                           ", 2.0], thickness: 0.2, height: 2.0}\n";
  const auto tree = obstacles::build_octree(obstacles::parse_map_description(yaml, "wall"));
  return obstacles::make_map(*tree, obstacles::MapOptions{}, "wall_at_" + std::to_string(face));
}

struct StandRun {
  RunResult result;
  std::filesystem::path log;
};

// The standing robot for `duration` against `map`; plans report `plan_clearance`.
StandRun stand(const std::shared_ptr<const obstacles::ObstacleMap>& map, double duration, double plan_clearance,
          const std::string& name) {
  Scenario s = make_walk_scenario(Vec2(0.0, 0.0), duration);
  s.name = name;
  Script script;
  script.tamper = [plan_clearance](planner::Plan& p) { p.obstacle_clearance = plan_clearance; };
  ScriptedDriver driver(script);
  StandRun r;
  r.log = scratch_dir("world-obstacles") / (name + ".jsonl");
  std::ofstream out(r.log);
  RunLogWriter log(out);
  World world(s, kConfig, WorldOptions{}, map);
  r.result = world.run(driver, &log);
  write_map_sidecar(*map, r.log.string());
  return r;
}

}  // namespace

TEST(WorldObstacles, StartInsideTheBodyRadiusOfAWallIsAnObstacleContactAtTimeZero) {
  const auto map = wall_at(0.3);  // CoM at the origin: clearance 0.3 - 0.5 = -0.2 m
  const StandRun r = stand(map, 2.0, -0.2, "contact");
  EXPECT_EQ(r.result.outcome, RunResult::Outcome::Failure);
  EXPECT_EQ(r.result.failure, FailureKind::ObstacleContact) << r.result.failure_detail;
  EXPECT_DOUBLE_EQ(r.result.failure_time, 0.0);
  const auto lines = read_lines(r.log);
  const json* event = nullptr;
  for (const auto& l : lines)
    if (l["type"] == "event" && l["kind"] == "failure") event = &l;
  ASSERT_NE(event, nullptr);
  EXPECT_EQ((*event)["failure"], "obstacle_contact");
  EXPECT_NEAR((*event)["clearance"].get<double>(), -0.2, 1e-9);  // by hand: the wall's face is at x = 0.3
  EXPECT_NEAR((*event)["nearest"][0].get<double>(), 0.3, 1e-9);
  EXPECT_NEAR((*event)["nearest"][1].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(lines[1]["measured_obstacle_clearance"].get<double>(), -0.2, 1e-9);
  const CheckResult check = check_runlog(r.log.string());  // reads the sidecar
  EXPECT_EQ(check.status, 0) << check.output;
  EXPECT_NE(check.output.find("obstacles checked"), std::string::npos) << check.output;
}

TEST(WorldObstacles, ClearanceIsLoggedAtEveryStepAndTheHeaderNamesTheMap) {
  const auto map = wall_at(0.8);  // clearance 0.3 m
  const StandRun r = stand(map, 2.0, 0.3, "clear");
  EXPECT_EQ(r.result.outcome, RunResult::Outcome::Completed) << r.result.failure_detail;
  ASSERT_TRUE(r.result.min_obstacle_clearance.has_value());
  EXPECT_NEAR(*r.result.min_obstacle_clearance, 0.3, 1e-9);
  const auto lines = read_lines(r.log);
  EXPECT_EQ(lines.front()["map"], map->source());
  EXPECT_EQ(lines.front()["obstacle_radius"].get<double>(), kConfig.robot.obstacle_radius);
  int steps = 0;
  for (const auto& l : lines)
    if (l["type"] == "step") {
      ++steps;
      EXPECT_NEAR(l["measured_obstacle_clearance"].get<double>(), 0.3, 1e-9);
    }
  EXPECT_EQ(steps, 21);
  EXPECT_NEAR(lines.back()["min_obstacle_clearance"].get<double>(), 0.3, 1e-9);
  const CheckResult check = check_runlog(r.log.string());
  EXPECT_EQ(check.status, 0) << check.output;
}

TEST(WorldObstacles, CheckerRecomputesTheClearanceFromTheOccupancyAndFailsOnTamperedLogs) {
  const auto map = wall_at(0.8);
  const StandRun r = stand(map, 1.0, 0.3, "tamper");
  const auto lines = read_lines(r.log);
  const auto dir = r.log.parent_path();
  auto unmeasured = lines;  // without the logged clearance: only the occupancy speaks
  for (auto& l : unmeasured)
    if (l["type"] == "step") l["measured_obstacle_clearance"] = nullptr;
  auto copy_with_sidecar = [&](const std::string& name, const std::vector<json>& l) {
    const auto file = dir / name;
    write_lines(file, l);
    std::filesystem::copy_file(map_sidecar_path(r.log.string()), map_sidecar_path(file.string()),
                               std::filesystem::copy_options::overwrite_existing);
    return file.string();
  };
  {  // a larger body: 0.8 m from the wall is then a contact nobody logged
    auto l = unmeasured;
    l[0]["obstacle_radius"] = 0.9;
    const CheckResult c = check_runlog(copy_with_sidecar("radius.jsonl", l));
    EXPECT_EQ(c.status, 1) << c.output;
    EXPECT_NE(c.output.find("no obstacle_contact event is logged"), std::string::npos) << c.output;
  }
  {  // a wrong measured clearance
    auto l = lines;
    l[3]["measured_obstacle_clearance"] = 0.35;
    const CheckResult c = check_runlog(copy_with_sidecar("measured.jsonl", l));
    EXPECT_EQ(c.status, 1) << c.output;
    EXPECT_NE(c.output.find("obstacles: measured_obstacle_clearance 0.35"), std::string::npos) << c.output;
  }
  {  // the occupancy moved 0.5 m towards the robot: the check uses the data only
    const auto file = dir / "moved.jsonl";
    write_lines(file, unmeasured);
    std::ifstream in(map_sidecar_path(r.log.string()));
    json occ = json::parse(in);
    occ["origin"][0] = occ["origin"][0].get<double>() - 0.5;
    std::ofstream(map_sidecar_path(file.string())) << occ.dump();
    const CheckResult c = check_runlog(file.string());
    EXPECT_EQ(c.status, 1) << c.output;
    EXPECT_NE(c.output.find("no obstacle_contact event is logged"), std::string::npos) << c.output;
  }
  {  // the same log with its own sidecar passes
    const CheckResult c = check_runlog(copy_with_sidecar("same.jsonl", lines));
    EXPECT_EQ(c.status, 0) << c.output;
    const CheckResult u = check_runlog(copy_with_sidecar("unmeasured.jsonl", unmeasured));
    EXPECT_EQ(u.status, 0) << u.output;
  }
}

TEST(WorldObstacles, PlansThatSeeNoObstacleNearAWallMeanThePlannerHasNoMap) {
  const auto map = wall_at(1.5);  // 1.5 m from the CoM, within the planner's 3 m range
  const StandRun r = stand(map, 2.0, obstacles::kNoObstacleClearance, "no-map");
  EXPECT_EQ(r.result.failure, FailureKind::PlannerWithoutMap) << r.result.failure_detail;
  EXPECT_DOUBLE_EQ(r.result.failure_time, 0.0);
  EXPECT_NE(r.result.failure_detail.find("--map"), std::string::npos) << r.result.failure_detail;
  const CheckResult check = check_runlog(r.log.string());
  EXPECT_EQ(check.status, 0) << check.output;
  // Far from every obstacle, "none in range" is what a planner with the map says too.
  const StandRun far = stand(wall_at(4.0), 2.0, obstacles::kNoObstacleClearance, "far");
  EXPECT_EQ(far.result.outcome, RunResult::Outcome::Completed) << far.result.failure_detail;
}

TEST(WorldObstacles, MissingOrCorruptMapIsAScenarioError) {
  const auto dir = scratch_dir("world-maps");
  Scenario s = parse_scenario("map: nowhere\n", (dir / "s.yaml").string());
  try {
    World w(s, kConfig);
    FAIL() << "no exception";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find((dir / "s.yaml").string() + ": key 'map': map 'nowhere': file not found (looked in: "), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  std::ofstream(dir / "bad.bt") << "# Octomap OcTree binary file\nid OcTree\nsize 12\nres 0.05\ndata\n\x01\x02";
  s = parse_scenario("map: bad.bt\n", (dir / "s.yaml").string());  // found next to the scenario
  EXPECT_EQ(resolve_scenario_map(s), (dir / "bad.bt").string());
  try {
    World w(s, kConfig);
    FAIL() << "no exception";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("key 'map': map '" + (dir / "bad.bt").string() + "': truncated or corrupt"), std::string::npos) << m;
  }
  // No map named: none loaded.
  EXPECT_EQ(World(make_walk_scenario(Vec2(0.3, 0.0), 1.0), kConfig).map(), nullptr);
}

TEST(WorldObstacles, ShippedScenarioMapsResolveToTheBuiltMaps) {
  const Scenario s = load_scenario(std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/corridor.yaml");
  EXPECT_EQ(resolve_scenario_map(s), obstacles::generated_map_dir() + "/corridor.bt");
  const auto map = load_scenario_map(s, kConfig.robot);
  ASSERT_NE(map, nullptr);
  EXPECT_EQ(map->options().body_height, kConfig.robot.body_height);
}
