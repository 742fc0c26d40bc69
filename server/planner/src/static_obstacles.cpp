#include "static_obstacles.hpp"

#include <sstream>

namespace safewalk::planner {

static_assert(kNoObstacleClearance == obstacles::kNoObstacleClearance,
              "a plan reports the obstacle query's \"nothing in range\" clearance");

StaticObstacles::StaticObstacles(const PlannerConfig& config, std::shared_ptr<const obstacles::ObstacleMap> map)
    : tau_(config.mpc.tau), N_(config.mpc.horizon_samples) {
  if (!map) return;
  obstacles::QuerySettings qs;
  qs.radius = config.robot.obstacle_radius;
  query_ = std::make_unique<obstacles::ObstacleQuery>(std::move(map), qs);
  points_.assign(N_ + 1, Vec2::Zero());
  fallback_.assign(N_ + 1, Vec2::Zero());
  out_.assign(N_ + 1, obstacles::Halfspace{});
  plan_points_.reserve(N_ + 1);
}

void StaticObstacles::halfspaces(const RobotState& s, const PreviousPlan& previous, PeriodData& data) {
  for (auto& h : data.obstacles) h.active = false;
  if (!query_) return;
  for (int i = 1; i <= N_; ++i) {
    points_[i] = previous.com_at(s.stamp + i * tau_, tau_, s.com);
    fallback_[i] = data.obstacles[i].normal;
  }
  query_->halfspaces(points_.data() + 1, N_, out_.data() + 1, fallback_.data() + 1);
  for (int i = 1; i <= N_; ++i) {
    const obstacles::Halfspace& h = out_[i];
    data.obstacles[i].active = h.active();
    data.obstacles[i].normal = h.normal;
    data.obstacles[i].offset = h.offset;
  }
}

bool StaticObstacles::verify(Plan& plan, std::string* why) {
  if (!query_ || plan.samples.empty()) return true;
  plan_points_.clear();
  for (const PlanSample& p : plan.samples) plan_points_.push_back(p.com);
  const obstacles::Clearance c = query_->verify(plan_points_.data(), static_cast<int>(plan_points_.size()));
  plan.obstacle_clearance = c.clearance;
  if (c.status != obstacles::ClearanceStatus::Contact) return true;
  std::ostringstream m;
  m << "plan rejected by the obstacle check: sample " << c.worst << " is " << -c.clearance
    << " m into a static obstacle";
  *why = m.str();
  return false;
}

}  // namespace safewalk::planner
