// safewalk::sim (private) — the progress and comfort figures of a run,
// accumulated once per period by the world loop (WorldRun::observe and
// apply) and written into the RunResult at its end: signed progress along the
// reference, the smallest clearance to a person, the time within the comfort
// distance d_ref, the integrated squared jerk. docs/results.md (metrics)
// gives their formulas.
#pragma once

#include "safewalk/planner/types.hpp"
#include "safewalk/sim/run_result.hpp"

#include <optional>
#include <vector>

namespace safewalk::sim {

class ProgressMetrics {
 public:
  /// robot_radius = D_robot, default_person_radius for people without one,
  /// comfort_distance = d_ref (CoM to person centre).
  ProgressMetrics(double robot_radius, double default_person_radius, double comfort_distance);

  /// The state at time t (CoM position com) with the people then and the goal
  /// in force (null: none) until the next state.
  void observe(double t, const Vec2& com, const std::vector<Person>& people, const planner::WalkGoal* goal);
  /// The jerk applied over one period of tau seconds.
  void apply(const Vec2& jerk, double tau);
  /// Writes progress, position_goal, min_person_clearance, comfort_time,
  /// jerk_squared_integral into `result`.
  void write(RunResult& result) const;

 private:
  double robot_radius_, default_person_radius_, comfort_distance_;
  std::optional<double> last_t_;
  Vec2 last_com_ = Vec2::Zero();
  std::optional<Vec2> last_direction_;  // unit reference in force since the last state
  bool last_within_comfort_ = false;
  std::optional<double> progress_;
  bool position_goal_ = false;
  std::optional<double> min_clearance_;
  double comfort_time_ = 0.0;
  double jerk_squared_integral_ = 0.0;
};

}  // namespace safewalk::sim
