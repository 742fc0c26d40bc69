// The planner's answers to single states: no goal, bad input, bad
// configuration.
#include "closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

TEST(Planner, NoGoalStandsAndSaysSo) {
  Planner planner(default_config());
  const Plan& p = planner.plan(standing_state());
  EXPECT_EQ(p.status, PlanStatus::NoGoal);
  ASSERT_EQ(p.samples.size(), 19u);
  EXPECT_LT(p.samples.back().com_velocity.norm(), 0.2);
}

TEST(PlannerBadInput, NaNStateIsRefusedAndTheNextStatePlans) {
  Planner planner(default_config());
  planner.set_goal(velocity_goal(0.3));
  RobotState s = standing_state();
  const Plan ok = planner.plan(s);
  ASSERT_EQ(ok.status, PlanStatus::Walking);
  RobotState bad = s;
  bad.seq = 1;
  bad.com_velocity.y() = std::numeric_limits<double>::quiet_NaN();
  const Plan& p = planner.plan(bad);
  EXPECT_EQ(p.status, PlanStatus::InvalidInput);
  EXPECT_EQ(p.state_seq, 1u);
  EXPECT_NE(p.message.find("state.com_velocity.y"), std::string::npos) << p.message;
  EXPECT_TRUE(p.samples.empty());
  advance(s, ok, planner.config());
  s.seq = 2;
  EXPECT_EQ(planner.plan(s).status, PlanStatus::Walking);
}

TEST(PlannerBadInput, InfAndFarCoMAndBadPhase) {
  Planner planner(default_config());
  planner.set_goal(velocity_goal(0.3));
  RobotState s = standing_state();
  s.support.theta = std::numeric_limits<double>::infinity();
  EXPECT_NE(planner.plan(s).message.find("state.support.theta"), std::string::npos);
  s = standing_state();
  s.com = Vec2(2.0, 0.0);
  const Plan& far = planner.plan(s);
  EXPECT_EQ(far.status, PlanStatus::InvalidInput);
  EXPECT_NE(far.message.find("kinematic region"), std::string::npos) << far.message;
  s = standing_state();
  s.step_elapsed = 3.0;
  EXPECT_NE(planner.plan(s).message.find("state.step_elapsed"), std::string::npos);
  EXPECT_EQ(planner.plan(standing_state()).status, PlanStatus::Walking);
}

TEST(PlannerBadInput, RejectedGoalKeepsThePreviousOne) {
  Planner planner(default_config());
  ASSERT_EQ(planner.set_goal(velocity_goal(0.3)), "");
  WalkGoal bad = velocity_goal(std::nan(""));
  EXPECT_NE(planner.set_goal(bad).find("goal.velocity.x"), std::string::npos);
  WalkGoal fast = velocity_goal(7.0);
  EXPECT_NE(planner.set_goal(fast).find("impossible goal"), std::string::npos);
  const Plan& p = planner.plan(standing_state());
  EXPECT_EQ(p.status, PlanStatus::InvalidInput);
  EXPECT_NE(p.message.find("previous goal kept"), std::string::npos);
  ASSERT_FALSE(p.samples.empty());  // still a plan, from the kept goal
  RobotState s = standing_state();
  s.seq = 1;
  const Plan& q = planner.plan(s);
  EXPECT_EQ(q.status, PlanStatus::Walking);  // reported once, then plans normally
  // Still walking (the 0.3 m/s goal was kept): moving mid-horizon (plans end at rest, x_N in T_Omega).
  EXPECT_GT(q.samples[q.samples.size() / 2].com_velocity.x(), 0.1);
}

TEST(PlannerBadInput, CrowdWithNegativeRadiusOrTooManyPeopleIsRefused) {
  PlannerConfig cfg = default_config();
  cfg.crowd.max_people = 10;
  Planner planner(cfg);
  planner.set_goal(velocity_goal(0.3));
  CrowdObservation o;
  o.people.resize(1);
  o.people[0].position = Vec2(3, 0);
  o.people[0].radius = -0.5;
  EXPECT_NE(planner.set_crowd(o).find("crowd.people[0].radius is negative"), std::string::npos);
  o.people.assign(11, Person{});
  EXPECT_NE(planner.set_crowd(o).find("more than crowd.max_people"), std::string::npos);
  o.people.assign(1, Person{});
  o.people[0].position = Vec2(std::numeric_limits<double>::infinity(), 0);
  EXPECT_NE(planner.set_crowd(o).find("crowd.people[0].position.x"), std::string::npos);
  EXPECT_EQ(planner.plan(standing_state()).status, PlanStatus::InvalidInput);
}

// Every plan says what became of the latest goal, until the next goal: a
// refusal is not only the one PLAN_INVALID_INPUT that follows it.
TEST(PlannerBadInput, EveryPlanReportsTheLatestGoalsFate) {
  Planner planner(default_config());
  RobotState s = standing_state();
  EXPECT_EQ(planner.plan(s).goal_fate, GoalFate::None);
  WalkGoal good = velocity_goal(0.3);
  good.seq = 3;
  ASSERT_EQ(planner.set_goal(good), "");
  Plan p = planner.plan(s);
  EXPECT_EQ(p.goal_seq, 3u);
  EXPECT_EQ(p.goal_fate, GoalFate::Accepted);
  EXPECT_TRUE(p.goal_message.empty());
  WalkGoal bad = velocity_goal(0.3);
  bad.seq = 4;
  bad.velocity.x() = std::numeric_limits<double>::quiet_NaN();
  ASSERT_NE(planner.set_goal(bad), "");
  for (int k = 0; k < 3; ++k) {
    advance(s, p, planner.config());
    s.seq += 1;
    p = planner.plan(s);
    EXPECT_EQ(p.status, k == 0 ? PlanStatus::InvalidInput : PlanStatus::Walking) << p.message;
    EXPECT_EQ(p.goal_seq, 4u);
    EXPECT_EQ(p.goal_fate, GoalFate::Refused);
    EXPECT_NE(p.goal_message.find("goal.velocity.x"), std::string::npos) << p.goal_message;
  }
  planner.refuse_goal(5, "goal.mode: 9 is not a GoalMode (0..2)");
  advance(s, p, planner.config());
  s.seq += 1;
  p = planner.plan(s);
  EXPECT_EQ(p.status, PlanStatus::InvalidInput);
  EXPECT_EQ(p.goal_seq, 5u);
  EXPECT_EQ(p.goal_message, "goal.mode: 9 is not a GoalMode (0..2)");
  good.seq = 6;
  ASSERT_EQ(planner.set_goal(good), "");
  advance(s, p, planner.config());
  s.seq += 1;
  p = planner.plan(s);
  EXPECT_EQ(p.status, PlanStatus::Walking);
  EXPECT_EQ(p.goal_seq, 6u);
  EXPECT_EQ(p.goal_fate, GoalFate::Accepted);
}

TEST(PlannerConfigTest, UnknownStrategyAndBadValuesAreNamed) {
  EXPECT_THROW(parse_strategy("fastest"), ConfigError);
  try {
    parse_strategy("fastest");
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown strategy 'fastest'"), std::string::npos);
  }
  PlannerConfig c;
  c.robot.foot_length = -1;
  EXPECT_NE(c.validate().find("robot.foot_length"), std::string::npos);
  EXPECT_THROW(load_config("/nonexistent/server.yaml"), ConfigError);
  for (const char* s : {"emergency_stop", "deferrable_stop", "mitigation", "mitigation_relaxed", "collision_first"})
    EXPECT_STREQ(to_string(parse_strategy(s)), s);
}
