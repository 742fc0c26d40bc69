#include "safewalk/sim/plant.hpp"

namespace safewalk::sim {

ComState integrate_jerk(const ComState& x, const Vec2& jerk, double dt) {
  const double dt2 = dt * dt;
  const double dt3 = dt2 * dt;
  ComState next;
  next.position = x.position + x.velocity * dt + x.acceleration * (dt2 / 2.0) + jerk * (dt3 / 6.0);
  next.velocity = x.velocity + x.acceleration * dt + jerk * (dt2 / 2.0);
  next.acceleration = x.acceleration + jerk * dt;
  return next;
}

Vec2 centre_of_pressure(const ComState& x, double omega) {
  return x.position - x.acceleration / (omega * omega);  // (7.2b)
}

Vec2 capture_point(const ComState& x, double omega) { return x.position + x.velocity / omega; }

RobotPlant::RobotPlant(const ComState& com, const Footstep& support, double step_elapsed,
                       double time)
    : com_(com), support_(support), step_elapsed_(step_elapsed), time_(time) {
  support_.start_time = time - step_elapsed;
  previous_support_ = support_;
}

FootEvent RobotPlant::advance(const Vec2& jerk, double dt, const Footstep* next) {
  com_ = integrate_jerk(com_, jerk, dt);
  time_ += dt;
  const Footstep before = support_;
  const FootEvent event = planner::advance_support(support_, step_elapsed_, dt, time_, next);
  if (event == FootEvent::Switched) previous_support_ = before;
  return event;
}

}  // namespace safewalk::sim
