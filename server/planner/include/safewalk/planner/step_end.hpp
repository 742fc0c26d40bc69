// safewalk::planner — the step-end rule: how the foot on the ground changes
// over one period of a followed plan. The simulator's plant
// (sim::RobotPlant::advance) and the client library's next state
// (client::next_support) both apply it, so a robot built on the client walks
// exactly as the simulated one. Header-only: the client does not link the
// planner and installs this header beside types.hpp.
#pragma once

#include "safewalk/planner/types.hpp"

#include <cstdint>

namespace safewalk::planner {

/// Tolerance (s) on "step_elapsed reached the step duration", so that eight
/// additions of 0.1 s end a 0.8 s step.
inline constexpr double kStepEndTolerance = 1e-6;

/// What one period did to the support foot.
enum class StepEnd : std::uint8_t {
  Kept,      ///< the step is not over: still on the same foot
  Switched,  ///< the step ended: the support is the next footstep
  Overrun    ///< the step ended with no next footstep: still on the same foot,
             ///< its duration extended to one period from now (the time left
             ///< the planner needs on the support foot)
};

/// Advances the support foot over one period of `dt` seconds that ends at
/// `time_after`. `support.duration` is the step's duration as the followed
/// plan gives it; `step_elapsed` is the time on the foot before the period,
/// and after it on return. When step_elapsed + dt reaches the duration (to
/// kStepEndTolerance) the foot becomes `*next`, touching down when the step
/// ended (`start_time = time_after - overshoot`, step_elapsed = overshoot,
/// 0 when durations are whole periods); with `next == nullptr` the robot
/// stays on its foot for one more period (StepEnd::Overrun).
inline StepEnd advance_support(Footstep& support, double& step_elapsed, double dt, double time_after,
                               const Footstep* next) {
  step_elapsed += dt;
  if (step_elapsed + kStepEndTolerance < support.duration) return StepEnd::Kept;
  if (next == nullptr) {
    support.duration = step_elapsed + dt;
    return StepEnd::Overrun;
  }
  double overshoot = step_elapsed - support.duration;
  if (overshoot < kStepEndTolerance) overshoot = 0.0;
  support = *next;
  support.start_time = time_after - overshoot;
  step_elapsed = overshoot;
  return StepEnd::Switched;
}

}  // namespace safewalk::planner
