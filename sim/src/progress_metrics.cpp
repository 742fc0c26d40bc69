#include "progress_metrics.hpp"

#include "safewalk/sim/constraints.hpp"

#include <algorithm>

namespace safewalk::sim {

namespace {

constexpr double kMinDirectionNorm = 1e-9;  // m or m/s: a reference this short has no direction

}  // namespace

ProgressMetrics::ProgressMetrics(double robot_radius, double default_person_radius, double comfort_distance)
    : robot_radius_(robot_radius), default_person_radius_(default_person_radius), comfort_distance_(comfort_distance) {}

void ProgressMetrics::observe(double t, const Vec2& com, const std::vector<Person>& people,
                              const planner::WalkGoal* goal) {
  if (last_t_) {
    if (last_direction_) progress_ = progress_.value_or(0.0) + (com - last_com_).dot(*last_direction_);
    if (last_within_comfort_) comfort_time_ += t - *last_t_;
  }
  bool within = false;
  for (const auto& person : people) {
    const Contact c = check_contact(com, Vec2::Zero(), robot_radius_, person, default_person_radius_);
    if (!min_clearance_ || c.clearance < *min_clearance_) min_clearance_ = c.clearance;
    within = within || c.distance < comfort_distance_;
  }
  last_within_comfort_ = within;
  last_direction_.reset();
  if (goal != nullptr) {
    const bool position = goal->mode == planner::GoalMode::Position;
    position_goal_ = position_goal_ || position;
    const Vec2 reference = position ? Vec2(goal->position - com) : goal->velocity;
    if (reference.norm() > kMinDirectionNorm) {
      last_direction_ = reference.normalized();
      if (!progress_) progress_ = 0.0;
    }
  }
  last_t_ = t;
  last_com_ = com;
}

void ProgressMetrics::apply(const Vec2& jerk, double tau) { jerk_squared_integral_ += jerk.squaredNorm() * tau; }

void ProgressMetrics::write(RunResult& result) const {
  result.progress = progress_;
  result.position_goal = position_goal_;
  result.min_person_clearance = min_clearance_;
  result.comfort_time = comfort_time_;
  result.jerk_squared_integral = jerk_squared_integral_;
}

}  // namespace safewalk::sim
