// Failure detection on hand-made states: (7.11a-c) and collisions.
#include "safewalk/sim/constraints.hpp"
#include "safewalk/sim/plant.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk::sim;
using safewalk::planner::Side;

namespace {
const RobotParams kRobot;  // table 8.1: l = 0.24, w = 0.14, W = L = 0.30, d0 = 0.01
constexpr double kTol = 1e-9;
Footstep foot(double x, double y, double theta, Side side) { return {Vec2(x, y), theta, side, 0.0, 0.8}; }
}  // namespace

TEST(Constraints, CopInsideTheFootIsAccepted) {  // (7.11a)
  const Footstep left = foot(0.0, 0.05, 0.0, Side::Left);
  EXPECT_TRUE(check_cop_in_support(kRobot, left, Vec2(0.0, 0.0), kTol).satisfied);   // the standing start
  EXPECT_TRUE(check_cop_in_support(kRobot, left, Vec2(0.12, 0.12), kTol).satisfied); // corner
  EXPECT_NEAR(check_cop_in_support(kRobot, left, Vec2(0.0, 0.05), kTol).margin, 0.07, 1e-12);
}

TEST(Constraints, CopOutsideTheFootIsDetected) {
  const Footstep left = foot(0.0, 0.05, 0.0, Side::Left);
  const auto front = check_cop_in_support(kRobot, left, Vec2(0.121, 0.05), kTol);
  EXPECT_FALSE(front.satisfied);
  EXPECT_NEAR(front.margin, -0.001, 1e-12);
  EXPECT_NE(front.detail.find("forward offset"), std::string::npos) << front.detail;
  const auto side = check_cop_in_support(kRobot, left, Vec2(0.0, -0.021), kTol);
  EXPECT_FALSE(side.satisfied);
  EXPECT_NE(side.detail.find("lateral offset"), std::string::npos) << side.detail;
  // The tolerance is a slack: 1e-10 m outside with 1e-9 slack is accepted.
  EXPECT_TRUE(check_cop_in_support(kRobot, left, Vec2(0.12 + 1e-10, 0.05), kTol).satisfied);
}

TEST(Constraints, CopUsesTheFootFrame) {  // R(theta)^T (p - s) of (7.11a)
  const Footstep turned = foot(1.0, 1.0, M_PI / 2, Side::Left);  // foot's x axis = world y
  EXPECT_TRUE(check_cop_in_support(kRobot, turned, Vec2(1.0, 1.11), kTol).satisfied);
  EXPECT_FALSE(check_cop_in_support(kRobot, turned, Vec2(1.11, 1.0), kTol).satisfied);
  EXPECT_NEAR(in_foot_frame(turned, Vec2(1.0, 1.11)).x(), 0.11, 1e-12);
}

TEST(Constraints, ComRegionDependsOnTheSupportSide) {  // (7.11b)
  const Footstep left = foot(0.0, 0.05, 0.0, Side::Left);
  const Footstep right = foot(0.0, -0.05, 0.0, Side::Right);
  EXPECT_TRUE(check_com_in_region(kRobot, left, Vec2(0.0, 0.0), kTol).satisfied);   // offset -0.05 in [-W, 0]
  EXPECT_FALSE(check_com_in_region(kRobot, left, Vec2(0.0, 0.06), kTol).satisfied); // offset +0.01
  EXPECT_FALSE(check_com_in_region(kRobot, left, Vec2(0.0, -0.26), kTol).satisfied);// offset -0.31
  EXPECT_TRUE(check_com_in_region(kRobot, right, Vec2(0.15, 0.2), kTol).satisfied); // offset 0.25, dx L/2
  EXPECT_FALSE(check_com_in_region(kRobot, right, Vec2(0.0, -0.06), kTol).satisfied);
  EXPECT_FALSE(check_com_in_region(kRobot, right, Vec2(0.16, 0.0), kTol).satisfied);
}

TEST(Constraints, StepPlacement) {  // (7.11c): gap w + d0 = 0.15
  const Footstep left = foot(0.0, 0.05, 0.0, Side::Left);
  EXPECT_TRUE(check_step_placement(kRobot, left, foot(0.2, -0.10, 0.0, Side::Right), kTol).satisfied);
  const auto close = check_step_placement(kRobot, left, foot(0.2, -0.09, 0.0, Side::Right), kTol);
  EXPECT_FALSE(close.satisfied);
  EXPECT_NEAR(close.margin, -0.01, 1e-12);
  const Footstep right = foot(0.0, -0.10, 0.0, Side::Right);
  EXPECT_TRUE(check_step_placement(kRobot, right, foot(0.1, 0.05, 0.0, Side::Left), kTol).satisfied);
  EXPECT_FALSE(check_step_placement(kRobot, right, foot(0.1, 0.04, 0.0, Side::Left), kTol).satisfied);
  // Same foot twice: not alternating.
  const auto twice = check_step_placement(kRobot, left, foot(0.2, -0.3, 0.0, Side::Left), kTol);
  EXPECT_FALSE(twice.satisfied);
  EXPECT_NE(twice.detail.find("alternate"), std::string::npos);
}

TEST(Collisions, DistanceThresholdIsTheSumOfRadii) {
  safewalk::planner::Person p;
  p.position = Vec2(0.999, 0.0);
  p.radius = 0.5;
  EXPECT_TRUE(check_contact(Vec2::Zero(), Vec2::Zero(), 0.5, p, 0.5).colliding);
  p.position = Vec2(1.001, 0.0);
  EXPECT_FALSE(check_contact(Vec2::Zero(), Vec2::Zero(), 0.5, p, 0.5).colliding);
  p.radius = 0.0;  // not positive: the default D_person
  EXPECT_TRUE(check_contact(Vec2::Zero(), Vec2::Zero(), 0.5, p, 0.6).colliding);
}

TEST(Collisions, VelocitySigns) {  // tables 8.5-8.6: n from the robot to the person
  safewalk::planner::Person p;
  p.position = Vec2(0.6, 0.8);  // n = (0.6, 0.8)
  p.velocity = Vec2(-1.0, 0.0); // moving towards the robot
  const Contact toward = check_contact(Vec2::Zero(), Vec2(0.5, 0.0), 0.5, p, 0.5);
  EXPECT_NEAR(toward.normal.x(), 0.6, 1e-12);
  EXPECT_NEAR(toward.robot_velocity, 0.3, 1e-12);   // walking towards: positive
  EXPECT_NEAR(toward.person_velocity, 0.6, 1e-12);  // approaching: positive
  const Contact away = check_contact(Vec2::Zero(), Vec2(0.0, -0.5), 0.5, p, 0.5);
  EXPECT_NEAR(away.robot_velocity, -0.4, 1e-12);    // walking away: negative
}

TEST(Perception, BodiesIntersectingTheCircleArePublished) {  // (4.3)
  std::vector<safewalk::planner::Person> people(3);
  people[0].position = Vec2(10.4, 0.0);
  people[1].position = Vec2(10.6, 0.0);
  people[2].position = Vec2(0.0, -3.0);
  for (auto& p : people) p.radius = 0.5;
  const auto seen = perceive(people, Vec2::Zero(), 10.0, 0.5);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].position.x(), 10.4);
}
