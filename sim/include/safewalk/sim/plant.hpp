// safewalk::sim — the simulated robot: exact LIP CoM dynamics under a
// piecewise-constant jerk (7.1-7.5) and the support foot it stands on.
//
// Units SI, world frame, xy plane. The plant knows nothing about planning: it
// integrates the jerk it is given and switches feet when a step ends.
#pragma once

#include "safewalk/planner/step_end.hpp"
#include "safewalk/planner/types.hpp"

namespace safewalk::sim {

using planner::Footstep;
using planner::Side;
using planner::Vec2;

/// CoM state (7.1) of the linear inverted pendulum at constant height:
/// position c (m), velocity c_dot (m/s), acceleration c_ddot (m/s^2), per axis.
struct ComState {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  Vec2 acceleration = Vec2::Zero();
};

/// Exact solution of the continuous triple integrator (7.2a) after `dt`
/// seconds of constant `jerk` (m/s^3), written in closed form:
///   c(dt)      = c + c_dot dt + c_ddot dt^2/2 + j dt^3/6
///   c_dot(dt)  = c_dot + c_ddot dt + j dt^2/2
///   c_ddot(dt) = c_ddot + j dt
/// With dt = tau this is the discrete model (7.4a)-(7.5).
ComState integrate_jerk(const ComState& x, const Vec2& jerk, double dt);

/// Centre of pressure (7.2b): p = c - c_ddot / omega^2.
Vec2 centre_of_pressure(const ComState& x, double omega);

/// Instantaneous capture point (divergent component): xi = c + c_dot / omega.
Vec2 capture_point(const ComState& x, double omega);

/// What RobotPlant::advance did to the feet (the planner's step-end rule,
/// safewalk/planner/step_end.hpp).
using FootEvent = planner::StepEnd;

/// The robot: CoM state, clock, the foot on the ground and since when.
class RobotPlant {
 public:
  /// `support.start_time` is set to `time - step_elapsed`.
  RobotPlant(const ComState& com, const Footstep& support, double step_elapsed, double time);

  /// Applies `jerk` for `dt` seconds, advances the clock, and the feet by
  /// planner::advance_support: when step_elapsed reaches support().duration
  /// the support foot becomes `next` (touching down at the step's end time);
  /// with next == nullptr the robot stays on its foot (FootEvent::Overrun).
  FootEvent advance(const Vec2& jerk, double dt, const Footstep* next);

  /// The current step's duration as the latest plan sees it (s).
  void set_step_duration(double duration) { support_.duration = duration; }

  const ComState& com() const { return com_; }
  const Footstep& support() const { return support_; }
  /// The support foot before the last switch (== support() before any switch).
  const Footstep& previous_support() const { return previous_support_; }
  double step_elapsed() const { return step_elapsed_; }
  double time() const { return time_; }

 private:
  ComState com_;
  Footstep support_;
  Footstep previous_support_;
  double step_elapsed_;
  double time_;
};

}  // namespace safewalk::sim
