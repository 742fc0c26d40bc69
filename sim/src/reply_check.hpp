// safewalk::sim (private) — whether a planner's reply can be followed from
// the state it answers (world.hpp, step 2).
#pragma once

#include "safewalk/sim/constraints.hpp"
#include "safewalk/sim/driver.hpp"
#include "safewalk/sim/plant.hpp"

#include <string>

namespace safewalk::sim {

/// a and b are the same footstep: same side, position and orientation within kFootMatch.
bool same_foot(const Footstep& a, const Footstep& b);

/// Index of `support` among the plan's footsteps, -1 if absent.
int find_support(const planner::Plan& plan, const Footstep& support);

/// FailureKind::None, or why the reply cannot be followed.
struct Verdict {
  FailureKind failure = FailureKind::None;
  std::string detail;
};

/// Checks that `reply` can be followed from `state` (CoM state `x`): a plan
/// exists, a fresh one answers state.seq, the status is not
/// PLAN_INVALID_INPUT, the sample exists and has a finite jerk, a fresh
/// plan's samples[0] is `x` within `match_tolerance` and its footsteps[0] the
/// support foot; an older plan contains the support foot.
Verdict validate_reply(const PlanReply& reply, const planner::RobotState& state, const ComState& x,
                       double match_tolerance);

}  // namespace safewalk::sim
