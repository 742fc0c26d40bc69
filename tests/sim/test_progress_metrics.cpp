// The progress and comfort figures of a run (progress_metrics.hpp) on
// hand-made paths whose figures follow from geometry.
#include "progress_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk::sim;
namespace planner = safewalk::planner;

namespace {

constexpr double kTau = 0.1;          // s
constexpr double kRobotRadius = 0.5;  // m, D_robot
constexpr double kPersonRadius = 0.5; // m, D_person
constexpr double kComfort = 1.5;      // m, d_ref

planner::WalkGoal velocity_goal(const Vec2& v) {
  planner::WalkGoal g;
  g.mode = planner::GoalMode::Velocity;
  g.velocity = v;
  return g;
}

Person person_at(const Vec2& position) {
  Person p;
  p.id = 1;
  p.position = position;
  p.radius = kPersonRadius;
  return p;
}

}  // namespace

TEST(ProgressMetrics, WalkingBackwardsIsNegativeProgressAlongTheReference) {
  ProgressMetrics m(kRobotRadius, kPersonRadius, kComfort);
  const planner::WalkGoal goal = velocity_goal(Vec2(0.5, 0.0));
  for (int k = 0; k <= 10; ++k) m.observe(k * kTau, Vec2(-0.1 * k, 0.05 * k), {}, &goal);
  RunResult r;
  m.write(r);
  ASSERT_TRUE(r.progress.has_value());
  EXPECT_NEAR(*r.progress, -1.0, 1e-12);  // the sideways 0.5 m does not count
  EXPECT_FALSE(r.position_goal);
  EXPECT_FALSE(r.min_person_clearance.has_value());  // nobody around
  EXPECT_EQ(r.comfort_time, 0.0);
}

TEST(ProgressMetrics, DiagonalReferenceAndPositionGoal) {
  ProgressMetrics diagonal(kRobotRadius, kPersonRadius, kComfort);
  const planner::WalkGoal goal = velocity_goal(Vec2(0.3, 0.3));
  diagonal.observe(0.0, Vec2(0.0, 0.0), {}, &goal);
  diagonal.observe(kTau, Vec2(1.0, 0.0), {}, &goal);
  RunResult d;
  diagonal.write(d);
  EXPECT_NEAR(*d.progress, 1.0 / std::sqrt(2.0), 1e-12);

  // Straight to a position goal 5 m away: 5 m of progress; then a detour
  // sideways at the goal's distance counts for what it brings closer.
  ProgressMetrics to_goal(kRobotRadius, kPersonRadius, kComfort);
  planner::WalkGoal position;
  position.mode = planner::GoalMode::Position;
  position.position = Vec2(3.0, 4.0);
  for (int k = 0; k <= 10; ++k) to_goal.observe(k * kTau, Vec2(0.3 * k, 0.4 * k), {}, &position);
  RunResult g;
  to_goal.write(g);
  EXPECT_NEAR(*g.progress, 5.0, 1e-12);
  EXPECT_TRUE(g.position_goal);
  g.goal_reached_time = 1.0;
  EXPECT_TRUE(g.goal_reached());
}

TEST(ProgressMetrics, NoGoalNoProgress) {
  ProgressMetrics m(kRobotRadius, kPersonRadius, kComfort);
  for (int k = 0; k <= 3; ++k) m.observe(k * kTau, Vec2(0.1 * k, 0.0), {}, nullptr);
  RunResult r;
  m.write(r);
  EXPECT_FALSE(r.progress.has_value());
}

TEST(ProgressMetrics, ClearanceComfortTimeAndJerk) {
  ProgressMetrics m(kRobotRadius, kPersonRadius, kComfort);
  const planner::WalkGoal goal = velocity_goal(Vec2(0.5, 0.0));
  // The robot walks from x = 0 to x = 2 in 20 periods towards a person
  // standing at x = 3 (centre distance 3 - x, clearance 3 - x - 1).
  const std::vector<Person> people{person_at(Vec2(3.0, 0.0)), person_at(Vec2(-10.0, 0.0))};
  for (int k = 0; k <= 20; ++k) {
    m.observe(k * kTau, Vec2(0.1 * k, 0.0), people, &goal);
    if (k < 20) m.apply(Vec2(3.0, 4.0), kTau);  // |j|^2 = 25
  }
  RunResult r;
  m.write(r);
  ASSERT_TRUE(r.min_person_clearance.has_value());
  EXPECT_NEAR(*r.min_person_clearance, 3.0 - 2.0 - (kRobotRadius + kPersonRadius), 1e-12);
  // Within d_ref = 1.5 m of the person from x > 1.5, i.e. the states k = 16..19
  // start periods spent within it (left rectangles): 0.4 s.
  EXPECT_NEAR(r.comfort_time, 0.4, 1e-9);
  EXPECT_NEAR(r.jerk_squared_integral, 20 * 25.0 * kTau, 1e-9);
  EXPECT_NEAR(*r.progress, 2.0, 1e-12);
}
