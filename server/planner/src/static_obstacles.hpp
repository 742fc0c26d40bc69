// Static obstacles of the map, for the planner: the separating halfspace of
// each sample (the rows O_i; appendix C's linearization applied to the
// map), and the FCL check of the plan about to be published.
#pragma once

#include "previous_plan.hpp"
#include "problem.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"
#include "safewalk/planner/config.hpp"

#include <memory>
#include <string>
#include <vector>

namespace safewalk::planner {

class StaticObstacles {
 public:
  /// Without a map there are no obstacles: no halfspace, every plan passes.
  StaticObstacles(const PlannerConfig& config, std::shared_ptr<const obstacles::ObstacleMap> map);

  /// data.obstacles[1..N]: each sample's nearest obstacle point, seen from
  /// the previous plan's CoM at the same time (the current CoM for the
  /// first plan); the previous normals stand in inside an obstacle.
  void halfspaces(const RobotState& s, const PreviousPlan& previous, PeriodData& data);

  /// Checks the plan's samples against the map and sets its
  /// obstacle_clearance. False, with the reason in *why, when a sample is in
  /// contact.
  bool verify(Plan& plan, std::string* why);

 private:
  double tau_ = 0.0;
  int N_ = 0;
  std::unique_ptr<obstacles::ObstacleQuery> query_;
  std::vector<Vec2> points_, fallback_, plan_points_;
  std::vector<obstacles::Halfspace> out_;
};

}  // namespace safewalk::planner
