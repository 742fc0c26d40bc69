// safewalk::client — what a robot does with a plan: read its first sample
// (when it has one) and build the support fields of its next RobotState.
//
//   safewalk::RobotState state = ...;                // measured, seq k
//   states.write(state);
//   safewalk::WalkPlan plan = *plans.wait_for_sample(timeout);   // state_seq k
//   const safewalk::PlanSample* first = safewalk::client::first_sample(plan);
//   const safewalk::Vec2 jerk = first ? first->jerk() : safewalk::Vec2();  // none: hold still
//   ... apply jerk for plan.tau(), measure the CoM ...
//   state = safewalk::client::next_state(state, plan, plan.tau(), com, com_velocity, com_acceleration);
//
// The period is the plan's tau, which may change from plan to plan (variable
// step timing, docs/dds.md "Wire version"): follow each plan for its own tau.
//
// The pitfalls these helpers remove:
// - A plan may have no samples: PLAN_INVALID_INPUT (the state was refused)
//   has none, so samples[0] is out of range. first_sample() returns nullptr.
// - The foot schedule lives in the state: the planner reads the time left on
//   the support foot from support.duration - step_elapsed. A robot that
//   settles or stands has its footsteps[0].duration extended by the plan,
//   and the next state must carry that duration: with the old one the time
//   left runs out and every later state is refused (PLAN_INVALID_INPUT).
//   next_support() takes the duration from the plan, and switches to
//   footsteps[1] when the step ends, as the simulator (safewalk-sim) does.
#pragma once

#include "safewalk.h"  // generated
#include "safewalk/planner/types.hpp"

#include <cstdint>
#include <vector>

namespace safewalk::client {

// ---- plans ----------------------------------------------------------------

/// False for a plan without samples (PLAN_INVALID_INPUT, and any plan the
/// service could not fill): it has no jerk to apply.
bool has_samples(const safewalk::WalkPlan& plan);

/// samples[0] (the state answered; its jerk applies over [stamp, stamp +
/// tau]), or nullptr when the plan has no samples.
const safewalk::PlanSample* first_sample(const safewalk::WalkPlan& plan);

/// The index in plan.footsteps of the foot `support` (same side, position
/// and yaw to 1e-6 m/rad), -1 when the plan does not have it.
int find_footstep(const std::vector<planner::Footstep>& footsteps, const planner::Footstep& support);

// ---- the next state's support foot -----------------------------------------

/// What happened to the feet during one period.
enum class FootEvent : std::uint8_t {
  Kept,      ///< still on the same foot (walking mid-step, settling, standing)
  Switched,  ///< the step ended: the support is the plan's next footstep
  Overrun,   ///< the step ended but the plan has no next footstep: foot kept,
             ///< its duration extended to one period from now (the time left
             ///< the planner needs on the support foot)
  Held       ///< the plan has no footstep for the support foot (no samples): foot
             ///< kept, its duration extended by dt so the time left stays the same
};

/// The support fields of the next state, in the planner's types.
struct Support {
  planner::Footstep foot;    ///< the foot on the ground (its duration as the plan says)
  double step_elapsed = 0.0; ///< s since `foot` touched down
  FootEvent event = FootEvent::Kept;
};

/// The support after following, for `dt` seconds from `stamp`, the plan
/// whose footsteps are `footsteps`, standing on `support` for `step_elapsed`:
/// the foot's duration is the plan's (extended when settling); when
/// step_elapsed + dt reaches it (to 1e-6 s) the next footstep touches down
/// at the step's end (Switched; step_elapsed is the time since). Without a
/// footstep for `support` in the plan the robot holds (Held).
Support next_support(const planner::Footstep& support, double step_elapsed, double stamp,
                     const std::vector<planner::Footstep>& footsteps, double dt);

/// The same for the wire types: `answered` is the state `plan` answers.
Support next_support(const safewalk::RobotState& answered, const safewalk::WalkPlan& plan, double dt);

/// The next state to send after following `plan` (which answers `answered`)
/// for `dt` seconds (plan.tau(): its period): robot_id, seq + 1, stamp + dt, the measured CoM
/// (`com`, `com_velocity`, `com_acceleration`), support and step_elapsed from
/// next_support().
safewalk::RobotState next_state(const safewalk::RobotState& answered, const safewalk::WalkPlan& plan, double dt,
                                const safewalk::Vec2& com, const safewalk::Vec2& com_velocity,
                                const safewalk::Vec2& com_acceleration);

}  // namespace safewalk::client
