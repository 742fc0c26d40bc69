// Acceptance figures, in process with the real planner (config/server.yaml):
// the shipped scenarios run, their logs pass the independent checker, and
//  - demo (0.3 m/s reference): mean speed within 5 % after the first 3 s;
//  - goal_5m: the goal is reached, the robot stops with its capture point in
//    the support foot;
//  - every state is answered by a plan;
//  - crowd: every state answered by a fresh plan, never an older one; the
//    failure, if any, is a collision detected at the first logged instant
//    the discs overlap (recomputed from the log's own positions), and the
//    summary agrees with the step and event lines;
//  - corridor (map): the goal at the far end is reached, every logged CoM is
//    at least obstacle_radius from every obstacle voxel (brute force over the
//    octree's leaves, map_oracle.hpp), and so is every plan sample;
//  - doorway_crowd (map + people): no wall contact (people may be hit).
#include "checker_util.hpp"
#include "map_oracle.hpp"

#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/evaluation.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

using namespace safewalk;
using namespace safewalk::sim;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

struct Outcome {
  RunResult result;
  CheckResult check;
  std::filesystem::path log;
  std::string map_file;  ///< "" without a map
  planner::PlannerConfig config;
};

Outcome run_scenario(const std::string& name) {
  const Scenario scenario =
      load_scenario(std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
  const std::string config_file = default_config_file();
  const planner::PlannerConfig config =
      config_file.empty() ? planner::PlannerConfig{} : planner::load_config(config_file);
  WorldOptions options;
  options.strategy = planner::to_string(config.strategy);
  options.logged_plan_samples = -1;  // every sample of every plan, for the map checks
  World world(scenario, config, options);  // loads the scenario's map, if any
  planner::Planner planner(config, world.map());
  InProcessDriver driver(planner);
  Outcome o;
  o.config = config;
  o.log = scratch_dir("acceptance") / (name + ".jsonl");
  if (world.map()) {
    o.map_file = world.map()->source();
    write_map_sidecar(*world.map(), o.log.string());
  }
  {
    std::ofstream out(o.log);
    RunLogWriter log(out);
    o.result = world.run(driver, &log);
  }
  o.check = check_runlog(o.log.string());
  return o;
}

// Smallest brute-force clearance (distance - obstacle_radius) of every logged
// CoM and, when `plan_samples`, of every logged plan sample; with where it is.
struct MapClearance {
  double com = 1e9, plan = 1e9;
  double com_t = -1.0;
  int states = 0, samples = 0;
};
MapClearance brute_clearance(const Outcome& o) {
  const MapOracle oracle(o.map_file, o.config.robot.body_height);
  const double R = o.config.robot.obstacle_radius;
  MapClearance c;
  for (const auto& l : read_lines(o.log)) {
    if (l["type"] != "step") continue;
    const Vec2 com(l["com"][0].get<double>(), l["com"][1].get<double>());
    const double d = oracle.distance(com) - R;
    ++c.states;
    if (d < c.com) {
      c.com = d;
      c.com_t = l["t"].get<double>();
    }
    if (l.contains("plan"))
      for (const auto& p : l["plan"]) {
        ++c.samples;
        c.plan = std::min(c.plan, oracle.distance(Vec2(p["com"][0].get<double>(), p["com"][1].get<double>())) - R);
      }
  }
  return c;
}

}  // namespace

TEST(Acceptance, DemoWalksAtItsReferenceSpeed) {
  const Outcome o = run_scenario("demo");
  const RunResult& r = o.result;
  EXPECT_EQ(o.check.status, 0) << o.check.output;
  EXPECT_EQ(r.outcome, RunResult::Outcome::Completed) << r.failure_detail;
  EXPECT_EQ(r.states_sent, 200u);
  EXPECT_EQ(r.plans_received, r.states_sent);  // every state answered
  ASSERT_TRUE(r.mean_speed_after_3s.has_value());
  EXPECT_NEAR(*r.mean_speed_after_3s, 0.3, 0.05 * 0.3);
  EXPECT_NEAR(*r.mean_forward_speed_after_3s, 0.3, 0.05 * 0.3);
  RecordProperty("mean_speed_after_3s", std::to_string(*r.mean_speed_after_3s));
}

TEST(Acceptance, GoalFiveMetresAheadIsReachedAndTheRobotStops) {
  const Outcome o = run_scenario("goal_5m");
  const RunResult& r = o.result;
  EXPECT_EQ(o.check.status, 0) << o.check.output;
  EXPECT_EQ(r.outcome, RunResult::Outcome::Completed) << r.failure_detail;
  EXPECT_EQ(r.plans_received, r.states_sent);
  EXPECT_GE(r.goal_reached_time, 0.0);
  EXPECT_LE((r.final_com.position - Vec2(5.0, 0.0)).norm(), 0.10);
  EXPECT_LT(r.final_com.velocity.norm(), 0.05);
  // Capturability of the final state: xi = c + c_dot / omega in the support foot (7.11a).
  const double omega = std::sqrt(9.81 / 0.8);
  const Vec2 xi = r.final_com.position + r.final_com.velocity / omega;
  const Vec2 offset = in_foot_frame(r.final_support, xi);
  EXPECT_TRUE(r.capture_point_in_support)
      << "capture point (" << xi.x() << ", " << xi.y() << ") is at offset (" << offset.x() << ", "
      << offset.y() << ") from the " << planner::to_string(r.final_support.side)
      << " support foot; the foot is 0.24 x 0.14 m";
  RecordProperty("goal_reached_time", std::to_string(r.goal_reached_time));
}

// The default demo: through six people to a goal 8 m ahead, without collision,
// stopping capturable on the goal.
TEST(Acceptance, CrossingDemoReachesItsGoalWithoutCollision) {
  const Outcome o = run_scenario("crossing");
  const RunResult& r = o.result;
  EXPECT_EQ(o.check.status, 0) << o.check.output;
  EXPECT_EQ(r.outcome, RunResult::Outcome::Completed) << r.failure_detail;
  EXPECT_EQ(r.plans_received, r.states_sent);
  EXPECT_FALSE(r.collision.has_value());
  EXPECT_GE(r.goal_reached_time, 0.0);
  EXPECT_LE((r.final_com.position - Vec2(8.0, 0.0)).norm(), 0.10);
  EXPECT_LT(r.final_com.velocity.norm(), 0.05);
  EXPECT_TRUE(r.capture_point_in_support);
  // The goal is reported on the wire too: the last plans say PLAN_GOAL_REACHED.
  std::string last_status;
  for (const auto& l : read_lines(o.log))
    if (l["type"] == "step" && l["status"].is_string()) last_status = l["status"].get<std::string>();
  EXPECT_EQ(last_status, "PLAN_GOAL_REACHED");
  RecordProperty("goal_reached_time", std::to_string(r.goal_reached_time));
}

TEST(Acceptance, ReferenceSpeedAboveTheCapIsWalkedAtTheCap) {
  // Fixed 0.8 s steps and L = 0.30 m cap the mean speed near 0.46 m/s.
  const Outcome o = run_scenario("walk_05");
  EXPECT_EQ(o.check.status, 0) << o.check.output;
  EXPECT_EQ(o.result.outcome, RunResult::Outcome::Completed) << o.result.failure_detail;
  EXPECT_EQ(o.result.plans_received, o.result.states_sent);
  ASSERT_TRUE(o.result.mean_forward_speed_after_3s.has_value());
  EXPECT_GT(*o.result.mean_forward_speed_after_3s, 0.35);
  EXPECT_LT(*o.result.mean_forward_speed_after_3s, 0.5 + 1e-9);
}

TEST(Acceptance, CrowdRunLogIsConsistent) {
  const Outcome o = run_scenario("crowd");
  const RunResult& r = o.result;
  EXPECT_EQ(o.check.status, 0) << o.check.output;
  const auto lines = read_lines(o.log);
  ASSERT_GE(lines.size(), 3u);
  const json& header = lines.front();
  const json& summary = lines.back();
  ASSERT_EQ(summary["type"], "summary");
  const double robot_radius = header["robot"]["robot_radius"].get<double>();

  // Whatever happens in the crowd, the planner answers every state with a
  // fresh plan, and the robot never follows an older one.
  EXPECT_EQ(r.plans_received, r.states_sent);
  EXPECT_EQ(r.plans_stale, 0u);
  EXPECT_TRUE(r.failure == FailureKind::None || r.failure == FailureKind::Collision)
      << to_string(r.failure) << ": " << r.failure_detail;

  // The log's own positions: the first step whose discs overlap
  // (|c - m| < D_robot + D_person) and the path length, recomputed here.
  std::size_t steps = 0, requested = 0, fresh = 0;
  double path = 0.0, last_t = -1.0;
  std::optional<Vec2> previous_com;
  std::optional<double> first_contact_t;
  std::uint32_t first_contact_person = 0;
  double first_contact_distance = 0.0, first_contact_radii = 0.0;
  std::vector<json> events;
  for (const auto& l : lines) {
    if (l["type"] == "event") events.push_back(l);
    if (l["type"] != "step") continue;
    ++steps;
    last_t = l["t"].get<double>();
    const Vec2 com(l["com"][0].get<double>(), l["com"][1].get<double>());
    if (previous_com) path += (com - *previous_com).norm();
    previous_com = com;
    if (l["reply"] != "none") {
      ++requested;
      EXPECT_EQ(l["reply"], "fresh") << "t = " << last_t;
      EXPECT_FALSE(l["status"].is_null()) << "t = " << last_t;
    }
    if (l["reply"] == "fresh") ++fresh;
    EXPECT_TRUE(l["fallback"].is_null()) << "t = " << last_t;
    for (const auto& p : l["people"]) {
      const double d = (com - Vec2(p["x"].get<double>(), p["y"].get<double>())).norm();
      if (!first_contact_t && d < robot_radius + p["radius"].get<double>()) {
        first_contact_t = last_t;
        first_contact_person = p["id"].get<std::uint32_t>();
        first_contact_distance = d;
        first_contact_radii = robot_radius + p["radius"].get<double>();
      }
    }
  }

  // The summary agrees with the step lines.
  EXPECT_EQ(summary["states_sent"].get<std::size_t>(), requested);
  EXPECT_EQ(summary["plans_received"].get<std::size_t>(), fresh);
  EXPECT_EQ(summary["plans_stale"], 0);
  EXPECT_EQ(requested, steps - 1);  // the last state ends the run unplanned
  EXPECT_EQ(summary["end_time"].get<double>(), last_t);
  EXPECT_NEAR(summary["distance"].get<double>(), path, 1e-9);
  EXPECT_EQ(summary["final_com"], (*std::find_if(lines.rbegin(), lines.rend(),
                                                 [](const json& l) { return l["type"] == "step"; }))["com"]);
  int alarms = 0;
  std::optional<double> first_alarm;
  for (const auto& e : events)
    if (e["kind"] == "alarm") {
      ++alarms;
      if (!first_alarm) first_alarm = e["t"].get<double>();
    }
  EXPECT_EQ(summary["alarms"], alarms);
  EXPECT_EQ(summary["first_alarm_time"].is_null(), !first_alarm.has_value());
  if (first_alarm) {
    EXPECT_EQ(summary["first_alarm_time"].get<double>(), *first_alarm);
  }

  if (r.failure == FailureKind::None) {
    // Completed: no contact in the log, no collision event, the whole duration walked.
    EXPECT_FALSE(first_contact_t.has_value()) << "discs overlap at t = " << *first_contact_t;
    EXPECT_EQ(summary["outcome"], "completed");
    EXPECT_TRUE(summary["collision"].is_null());
    EXPECT_NEAR(last_t, header["duration"].get<double>(), 1e-9);
    return;
  }
  // A collision: detected at the first logged instant the discs overlap,
  // with the person and distance recomputed from the log.
  ASSERT_TRUE(first_contact_t.has_value()) << "a collision is reported but no logged discs overlap";
  EXPECT_EQ(summary["outcome"], "collision");
  EXPECT_EQ(summary["failure_time"].get<double>(), *first_contact_t);
  EXPECT_EQ(last_t, *first_contact_t);  // the run stops at its first failure
  ASSERT_FALSE(summary["collision"].is_null());
  EXPECT_EQ(summary["collision"]["person_id"], first_contact_person);
  EXPECT_EQ(summary["collision"]["t"].get<double>(), *first_contact_t);
  const auto hit = std::find_if(events.begin(), events.end(), [](const json& e) { return e["kind"] == "collision"; });
  ASSERT_NE(hit, events.end());
  EXPECT_EQ((*hit)["t"].get<double>(), *first_contact_t);
  EXPECT_EQ((*hit)["person_id"], first_contact_person);
  EXPECT_NEAR((*hit)["distance"].get<double>(), first_contact_distance, 1e-12);
  EXPECT_GT((*hit)["penetration"].get<double>(), 0.0);
  EXPECT_NEAR((*hit)["penetration"].get<double>(), first_contact_radii - first_contact_distance, 1e-12);
  ASSERT_TRUE(r.collision.has_value());
  EXPECT_EQ(r.collision->person_id, first_contact_person);
  EXPECT_NEAR(r.collision->contact.distance, first_contact_distance, 1e-12);
}

TEST(AcceptanceMaps, CorridorIsWalkedToItsGoalClearOfEveryObstacleVoxel) {
  const Outcome o = run_scenario("corridor");
  const RunResult& r = o.result;
  ASSERT_FALSE(o.map_file.empty());
  EXPECT_EQ(o.check.status, 0) << o.check.output;
  EXPECT_NE(o.check.output.find("obstacles checked"), std::string::npos) << o.check.output;
  EXPECT_EQ(r.outcome, RunResult::Outcome::Completed) << r.failure_detail;
  EXPECT_EQ(r.plans_received, r.states_sent);
  EXPECT_GE(r.goal_reached_time, 0.0);
  EXPECT_LE((r.final_com.position - Vec2(12.0, 0.0)).norm(), o.config.goal.position_tolerance);
  bool goal_event = false;
  for (const auto& l : read_lines(o.log)) goal_event |= l["type"] == "event" && l["kind"] == "goal_reached";
  EXPECT_TRUE(goal_event);
  const MapClearance c = brute_clearance(o);
  EXPECT_GT(c.states, 300);
  EXPECT_GT(c.samples, 300 * 10);
  EXPECT_GE(c.com, -1e-6) << "CoM into an obstacle at t = " << c.com_t;
  EXPECT_GE(c.plan, -1e-6);
  EXPECT_LT(c.com, 0.05);  // the single pillar at (6, -0.55) is passed close
  ASSERT_TRUE(r.min_obstacle_clearance.has_value());
  EXPECT_NEAR(*r.min_obstacle_clearance, c.com, 1e-9);  // the world's ObstacleQuery = brute force
  RecordProperty("goal_reached_time", std::to_string(r.goal_reached_time));
  RecordProperty("min_obstacle_clearance", std::to_string(c.com));
}

TEST(AcceptanceMaps, DoorwayCrowdHasNoWallContact) {
  const Outcome o = run_scenario("doorway_crowd");
  const RunResult& r = o.result;
  ASSERT_FALSE(o.map_file.empty());
  EXPECT_EQ(o.check.status, 0) << o.check.output;
  EXPECT_NE(r.failure, FailureKind::ObstacleContact) << r.failure_detail;
  EXPECT_NE(r.failure, FailureKind::PlannerWithoutMap) << r.failure_detail;
  EXPECT_NE(r.failure, FailureKind::PlannerSilent);
  EXPECT_NE(r.failure, FailureKind::InvalidPlan) << r.failure_detail;
  const MapClearance c = brute_clearance(o);
  EXPECT_GE(c.com, -1e-6) << "CoM into a wall at t = " << c.com_t;
  EXPECT_GE(c.plan, -1e-6);
  RecordProperty("outcome", to_string(r.outcome));
  RecordProperty("min_obstacle_clearance", std::to_string(c.com));
}

TEST(AcceptanceMaps, CheckerFailsWhenTheCorridorLogIsMovedIntoAWall) {
  const Outcome o = run_scenario("corridor");
  ASSERT_EQ(o.check.status, 0) << o.check.output;
  // Shift the whole walk 1.3 m to the left (CoM, CoP, feet, plan): the
  // dynamics still hold, but the body crosses the left wall (face y = 1.7).
  auto lines = read_lines(o.log);
  for (auto& l : lines) {
    if (l["type"] != "step") continue;
    l["com"][1] = l["com"][1].get<double>() + 1.3;
    l["cop"][1] = l["cop"][1].get<double>() + 1.3;
    l["support"]["y"] = l["support"]["y"].get<double>() + 1.3;
    if (!l["next_footstep"].is_null()) l["next_footstep"]["y"] = l["next_footstep"]["y"].get<double>() + 1.3;
    l["measured_obstacle_clearance"] = nullptr;
  }
  const auto file = o.log.parent_path() / "corridor-shifted.jsonl";
  write_lines(file, lines);
  std::filesystem::copy_file(map_sidecar_path(o.log.string()), map_sidecar_path(file.string()),
                             std::filesystem::copy_options::overwrite_existing);
  const CheckResult c = check_runlog(file.string());
  EXPECT_EQ(c.status, 1) << c.output;
  EXPECT_NE(c.output.find("obstacles: the CoM"), std::string::npos) << c.output;
}
