// Acceptance figures, in process with the real planner (config/server.yaml):
// the shipped scenarios run, their logs pass the independent checker, and
//  - demo (0.3 m/s reference): mean speed within 5 % after the first 3 s;
//  - goal_5m: the goal is reached, the robot stops with its capture point in
//    the support foot;
//  - every state is answered by a plan.
#include "checker_util.hpp"

#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/evaluation.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk;
using namespace safewalk::sim;
using namespace safewalk::sim::testing;

namespace {

struct Outcome {
  RunResult result;
  CheckResult check;
};

Outcome run_scenario(const std::string& name) {
  const Scenario scenario =
      load_scenario(std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml");
  const std::string config_file = default_config_file();
  const planner::PlannerConfig config =
      config_file.empty() ? planner::PlannerConfig{} : planner::load_config(config_file);
  planner::Planner planner(config);
  InProcessDriver driver(planner);
  WorldOptions options;
  options.strategy = planner::to_string(config.strategy);
  const auto file = scratch_dir("acceptance") / (name + ".jsonl");
  Outcome o;
  {
    std::ofstream out(file);
    RunLogWriter log(out);
    o.result = World(scenario, config, options).run(driver, &log);
  }
  o.check = check_runlog(file.string());
  return o;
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

TEST(Acceptance, ReferenceSpeedAboveTheCapIsWalkedAtTheCap) {
  // DESIGN.md: fixed 0.8 s steps and L = 0.30 m cap the mean speed near 0.46 m/s.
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
  EXPECT_EQ(o.check.status, 0) << o.check.output;
  // Whatever happens in the crowd, a failure is never the planner's silence.
  EXPECT_NE(o.result.failure, FailureKind::PlannerSilent);
  EXPECT_NE(o.result.failure, FailureKind::InvalidPlan) << o.result.failure_detail;
}
