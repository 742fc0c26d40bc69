// The world loop with scripted drivers: outcomes, failure detection,
// collisions, alarms, goals, perception, and the log it writes.
#include "fake_drivers.hpp"

#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

using namespace safewalk::sim;
using safewalk::sim::testing::Script;
using safewalk::sim::testing::ScriptedDriver;
using nlohmann::json;

namespace {

Scenario standing(double duration) {
  Scenario s = make_walk_scenario(Vec2(0.3, 0.0), duration);
  s.name = "standing";
  return s;
}

std::vector<json> parse_lines(const std::string& text) {
  std::vector<json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(json::parse(line));
  return lines;
}

const safewalk::planner::PlannerConfig kConfig;

}  // namespace

TEST(World, StandingRunCompletesAndLogsEveryState) {
  ScriptedDriver driver;
  World world(standing(2.0), kConfig);
  std::ostringstream text;
  RunLogWriter log(text);
  const RunResult r = world.run(driver, &log);
  EXPECT_EQ(r.outcome, RunResult::Outcome::Completed);
  EXPECT_EQ(r.states_sent, 20u);
  EXPECT_EQ(r.plans_received, 20u);
  EXPECT_NEAR(r.end_time, 2.0, 1e-12);
  EXPECT_TRUE(r.capture_point_in_support);
  ASSERT_EQ(driver.goals.size(), 1u);
  EXPECT_EQ(driver.goals[0].seq, 1u);

  const auto lines = parse_lines(text.str());
  ASSERT_EQ(lines.size(), 1u + 21u + 1u);  // header, 21 states (t = 0 .. 2), summary
  EXPECT_EQ(lines[0]["type"], "header");
  EXPECT_EQ(lines[0]["version"], 3);
  EXPECT_EQ(lines[0]["robot"]["foot_length"], 0.24);
  EXPECT_EQ(lines[0]["robot"]["foot_width"], 0.14);
  EXPECT_EQ(lines[1]["type"], "step");
  EXPECT_EQ(lines[1]["support"]["side"], "left");
  EXPECT_EQ(lines[1]["status"], "PLAN_WALKING");
  EXPECT_EQ(lines[1]["jerk"], json::array({0.0, 0.0}));
  // the plan's preview: its footsteps from the support foot, its CoM from the followed sample on
  ASSERT_FALSE(lines[1]["plan_footsteps"].empty());
  EXPECT_EQ(lines[1]["plan_footsteps"][0], lines[1]["support"]);
  EXPECT_EQ(lines[1]["horizon"].size(),
            lines[1]["plan_samples"].get<std::size_t>() - lines[1]["sample_index"].get<std::size_t>());
  EXPECT_EQ(lines[1]["horizon"][0], lines[1]["com"]);
  EXPECT_TRUE(lines[21]["jerk"].is_null());  // the last state: nothing applied
  EXPECT_EQ(lines[22]["type"], "summary");
  EXPECT_EQ(lines[22]["states_sent"], 20);
  EXPECT_EQ(lines[22]["outcome"], "completed");
}

TEST(World, CollisionIsDetectedWithItsVelocities) {
  Scenario s = standing(5.0);
  safewalk::planner::Person p;
  p.id = 3;
  p.position = Vec2(3.05, 0.0);
  p.velocity = Vec2(-1.0, 0.0);
  p.radius = 0.5;
  s.people.push_back(p);
  s.perception.range = 1.0;
  ScriptedDriver driver;
  World world(s, kConfig);
  const RunResult r = world.run(driver);
  // |c - m| = 3.05 - t < 1.0 first at t = 2.1 (2.0 gives 1.05).
  EXPECT_EQ(r.outcome, RunResult::Outcome::Collision);
  EXPECT_EQ(r.failure, FailureKind::Collision);
  EXPECT_NEAR(r.failure_time, 2.1, 1e-9);
  ASSERT_TRUE(r.collision.has_value());
  EXPECT_EQ(r.collision->person_id, 3u);
  EXPECT_NEAR(r.collision->contact.distance, 0.95, 1e-9);
  EXPECT_NEAR(r.collision->contact.robot_velocity, 0.0, 1e-12);
  EXPECT_NEAR(r.collision->contact.person_velocity, 1.0, 1e-12);  // approaching
  EXPECT_EQ(r.states_sent, 21u);  // t = 0 .. 2.0 were planned, 2.1 ended the run
  // Perception: the body meets the 1 m circle once 3.05 - t <= 1.5, i.e. t >= 1.6.
  ASSERT_EQ(driver.crowds.size(), 21u);
  for (std::size_t k = 0; k < driver.crowds.size(); ++k)
    EXPECT_EQ(driver.crowds[k].people.size(), k >= 16 ? 1u : 0u) << "period " << k;
  EXPECT_EQ(driver.crowds[16].people[0].id, 3u);
}

TEST(World, CopLeavingTheFootIsAFailureAtTheRightSample) {
  const double j = 10.0;  // m/s^3 along x from rest
  Script script;
  script.jerk = [j](const safewalk::planner::RobotState&) { return Vec2(j, 0.0); };
  ScriptedDriver driver(script);
  World world(standing(3.0), kConfig);
  const RunResult r = world.run(driver);
  // Oracle: the discrete model (7.4)-(7.5) and p = C x (7.4b) on axis x.
  const double tau = 0.1, w2 = 9.81 / 0.8;
  Eigen::Matrix3d A;
  A << 1, tau, tau * tau / 2, 0, 1, tau, 0, 0, 1;
  const Eigen::Vector3d B(tau * tau * tau / 6, tau * tau / 2, tau);
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  int expected = -1;
  for (int k = 0; k < 30 && expected < 0; ++k) {
    if (std::abs(x(0) - x(2) / w2) > 0.12) expected = k;
    x = A * x + B * j;
  }
  ASSERT_GT(expected, 0);
  EXPECT_EQ(r.failure, FailureKind::CopOutsideSupport);
  EXPECT_NEAR(r.failure_time, expected * tau, 1e-9);
  EXPECT_NE(r.failure_detail.find("7.11a"), std::string::npos) << r.failure_detail;
}

TEST(World, SilentPlannerAndInvalidPlansEndTheRun) {
  Script silent;
  silent.silent = true;
  ScriptedDriver quiet(silent);
  const RunResult a = World(standing(2.0), kConfig).run(quiet);
  EXPECT_EQ(a.failure, FailureKind::PlannerSilent);
  EXPECT_EQ(a.states_sent, 1u);
  EXPECT_EQ(a.plans_received, 0u);

  Script wrong_seq;
  wrong_seq.tamper = [](safewalk::planner::Plan& p) { p.state_seq += 1; };
  ScriptedDriver d1(wrong_seq);
  const RunResult b = World(standing(2.0), kConfig).run(d1);
  EXPECT_EQ(b.failure, FailureKind::InvalidPlan);
  EXPECT_NE(b.failure_detail.find("answers state 1, not state 0"), std::string::npos) << b.failure_detail;

  Script moved_foot;
  moved_foot.tamper = [](safewalk::planner::Plan& p) { p.footsteps[0].position.x() += 0.01; };
  ScriptedDriver d2(moved_foot);
  EXPECT_EQ(World(standing(2.0), kConfig).run(d2).failure, FailureKind::InvalidPlan);

  Script empty;
  empty.tamper = [](safewalk::planner::Plan& p) { p.samples.clear(); };
  ScriptedDriver d3(empty);
  EXPECT_EQ(World(standing(2.0), kConfig).run(d3).failure, FailureKind::InvalidPlan);

  Script refused;
  refused.tamper = [](safewalk::planner::Plan& p) {
    p.status = safewalk::planner::PlanStatus::InvalidInput;
    p.message = "goal.velocity: NaN";
  };
  ScriptedDriver d4(refused);
  const RunResult e = World(standing(2.0), kConfig).run(d4);
  EXPECT_EQ(e.failure, FailureKind::InvalidPlan);
  EXPECT_NE(e.failure_detail.find("goal.velocity"), std::string::npos);
}

TEST(World, BadStepPlacementIsAFailureWhenTheFootLands) {
  Script script;  // a right foot only 0.05 m to the right of the left foot: (7.11c) wants 0.15
  script.next = [](const safewalk::planner::RobotState& s) {
    return std::optional<Footstep>(Footstep{Vec2(0.0, 0.0), 0.0, Side::Right, s.stamp + 0.8, 0.8});
  };
  ScriptedDriver driver(script);
  const RunResult r = World(standing(3.0), kConfig).run(driver);
  EXPECT_EQ(r.failure, FailureKind::StepPlacement);
  EXPECT_NEAR(r.failure_time, 0.8, 1e-9);
}

TEST(World, AlarmsAreRisingEdgesOfThePredictedCollision) {
  Script script;
  script.collision_delay = [](const safewalk::planner::RobotState& s) {
    return (s.seq >= 10 && s.seq < 15) || s.seq >= 18 ? 5 : -1;
  };
  ScriptedDriver driver(script);
  std::ostringstream text;
  RunLogWriter log(text);
  const RunResult r = World(standing(2.5), kConfig).run(driver, &log);
  EXPECT_EQ(r.outcome, RunResult::Outcome::Completed);
  EXPECT_EQ(r.alarms, 2);
  EXPECT_NEAR(r.first_alarm_time, 1.0, 1e-9);
  int alarm_lines = 0;
  for (const auto& line : parse_lines(text.str()))
    if (line["type"] == "event" && line["kind"] == "alarm") {
      ++alarm_lines;
      EXPECT_EQ(line["collision_delay"], 5);
    }
  EXPECT_EQ(alarm_lines, 2);
}

TEST(World, GoalsAreSentOnTimeAndPositionGoalsReached) {
  Scenario s = standing(1.0);
  s.goals.clear();
  TimedGoal near;
  near.goal.mode = safewalk::planner::GoalMode::Position;
  near.goal.position = Vec2(0.05, 0.0);
  TimedGoal stop;
  stop.time = 0.5;
  stop.goal.mode = safewalk::planner::GoalMode::Stop;
  s.goals = {near, stop};
  ScriptedDriver driver;
  const RunResult r = World(s, kConfig).run(driver);
  ASSERT_EQ(driver.goals.size(), 2u);
  EXPECT_EQ(driver.goal_sent_before_state[0], 0u);
  EXPECT_EQ(driver.goal_sent_before_state[1], 5u);  // before the state at t = 0.5
  EXPECT_EQ(driver.goals[1].seq, 2u);
  EXPECT_NEAR(r.goal_reached_time, 0.0, 1e-12);  // within 0.10 m and at rest from the start
}

TEST(World, SolverFailureFollowsThePreviousPlan) {  // idl: PLAN_SOLVER_FAILURE = follow the previous plan
  Script script;
  script.samples = 5;
  script.tamper = [](safewalk::planner::Plan& p) {
    if (p.state_seq == 5 || p.state_seq == 6) {
      p.status = safewalk::planner::PlanStatus::SolverFailure;
      p.message = "max_iterations";
      p.samples.clear();
    }
  };
  ScriptedDriver driver(script);
  std::ostringstream text;
  RunLogWriter log(text);
  const RunResult r = World(standing(1.0), kConfig).run(driver, &log);
  EXPECT_EQ(r.outcome, RunResult::Outcome::Completed) << r.failure_detail;
  EXPECT_EQ(r.plans_received, 10u);
  EXPECT_EQ(r.plans_stale, 2u);
  int fallbacks = 0;
  for (const auto& line : parse_lines(text.str()))
    if (line["type"] == "step" && line["fallback"] == "previous_plan") {
      ++fallbacks;
      EXPECT_EQ(line["sample_index"], line["seq"].get<int>() - 4);  // the plan of state 4
      EXPECT_EQ(line["fallback_reason"], "PLAN_SOLVER_FAILURE: max_iterations");
    }
  EXPECT_EQ(fallbacks, 2);

  // A previous plan too short to follow, ending in motion: invalid (one
  // that ends at rest is followed to its end, then the robot stands).
  Script short_plans = script;
  short_plans.samples = 1;
  short_plans.jerk = [](const safewalk::planner::RobotState&) { return Vec2(0.05, 0.0); };
  ScriptedDriver d2(short_plans);
  const RunResult e = World(standing(1.0), kConfig).run(d2);
  EXPECT_EQ(e.failure, FailureKind::InvalidPlan);
  EXPECT_NEAR(e.failure_time, 0.5, 1e-9);
  EXPECT_NE(e.failure_detail.find("previous plan cannot be followed"), std::string::npos) << e.failure_detail;
}
