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
  step_elapsed_ += dt;
  if (step_elapsed_ + kStepEndTolerance < support_.duration) return FootEvent::None;
  if (next == nullptr) {
    // Still on the foot: it lasts one more period from now, so the state
    // keeps the period the planner needs on the support foot.
    support_.duration = step_elapsed_ + dt;
    return FootEvent::Overrun;
  }
  // The step ended `overshoot` seconds ago (0 when durations are multiples of dt).
  double overshoot = step_elapsed_ - support_.duration;
  if (overshoot < kStepEndTolerance) overshoot = 0.0;
  previous_support_ = support_;
  support_ = *next;
  step_elapsed_ = overshoot;
  support_.start_time = time_ - overshoot;
  return FootEvent::Switched;
}

}  // namespace safewalk::sim
