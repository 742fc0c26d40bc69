// Static obstacles in the walking MPC: the obstacle halfspaces are
// hard in every strategy, every published plan is verified with FCL.
#include "closed_loop.hpp"

#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk::planner;
using namespace safewalk::planner::test;
namespace obs = safewalk::obstacles;

namespace {

std::shared_ptr<const obs::ObstacleMap> map_from(const std::string& yaml) {
  const obs::MapDescription d = obs::parse_map_description(yaml, "test");
  const auto tree = obs::build_octree(d);
  return obs::make_map(*tree);
}

// A wall across the way at x in [3.0, 3.2], y in [-4, 4].
const char* kWallAhead = R"(
resolution: 0.05
bounds: {min: [-2, -5, -0.05], max: [8, 5, 2.5]}
floor: {thickness: 0.05}
obstacles:
  - {type: wall, from: [3.1, -4.0], to: [3.1, 4.0], thickness: 0.2, height: 2.0}
)";

WalkGoal position_goal(double x, double y) {
  WalkGoal g;
  g.mode = GoalMode::Position;
  g.position = Vec2(x, y);
  g.max_speed = 0.5;
  return g;
}

}  // namespace

TEST(PlannerObstacles, GoalBehindAWallStopsInFrontOfItUnderEveryStrategy) {
  const auto map = map_from(kWallAhead);
  for (Strategy s : {Strategy::EmergencyStop, Strategy::DeferrableStop, Strategy::Mitigation,
                     Strategy::MitigationRelaxed, Strategy::CollisionFirst}) {
    const PlannerConfig cfg = config_for(s);
    Planner planner(cfg, map);
    ASSERT_EQ(planner.set_goal(position_goal(6.0, 0.0)), "");
    obs::QuerySettings qs;
    qs.radius = cfg.robot.obstacle_radius;
    obs::ObstacleQuery check(map, qs);
    const auto run = run_loop(planner, standing_state(), 250);
    double min_gap = 1e9;
    for (const auto& r : run) {
      min_gap = std::min(min_gap, check.distance(r.state.com) - cfg.robot.obstacle_radius);
      ASSERT_FALSE(r.plan.samples.empty()) << to_string(s) << ": " << r.plan.message;
      for (const auto& p : r.plan.samples)
        EXPECT_GE(check.distance(p.com) - cfg.robot.obstacle_radius, -1e-6)
            << to_string(s) << " plans through the wall at t=" << r.state.stamp;
      if (r.plan.status == PlanStatus::Walking) {
        EXPECT_GE(r.plan.obstacle_clearance, -1e-6);
      }
    }
    EXPECT_GE(min_gap, -1e-6) << to_string(s);
    const RobotState& last = run.back().state;
    EXPECT_LT(last.com.x(), 3.0 - cfg.robot.obstacle_radius + 1e-6) << to_string(s);
    EXPECT_GT(last.com.x(), 1.5) << to_string(s) << ": it should get close to the wall";
    EXPECT_LT(last.com_velocity.norm(), 0.05) << to_string(s) << ": stopped in front of the wall";
  }
}

TEST(PlannerObstacles, CorridorWithPillarsIsWalkedToTheFarEnd) {
  const auto map =
      obs::load_map(obs::resolve_map_path("corridor"), obs::MapOptions{});  // built from config/maps/corridor.yaml
  const PlannerConfig cfg = config_for(Strategy::Mitigation);
  Planner planner(cfg, map);
  ASSERT_EQ(planner.set_goal(position_goal(12.0, 0.0)), "");
  obs::QuerySettings qs;
  qs.radius = cfg.robot.obstacle_radius;
  obs::ObstacleQuery check(map, qs);
  const auto run = run_loop(planner, standing_state(), 450);
  bool reached = false;
  for (const auto& r : run) {
    for (const auto& p : r.plan.samples) ASSERT_GE(check.distance(p.com) - cfg.robot.obstacle_radius, -1e-6);
    if ((r.state.com - Vec2(12.0, 0.0)).norm() < cfg.goal.position_tolerance &&
        r.state.com_velocity.norm() < cfg.goal.stop_speed)
      reached = true;
  }
  EXPECT_TRUE(reached) << "final CoM " << run.back().state.com.transpose();
}
