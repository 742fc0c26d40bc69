// safewalk::client — conversions between the generated wire types
// (idl/safewalk.idl, namespace safewalk) and the planner's plain C++ mirrors
// (safewalk/planner/types.hpp, header-only: no need to link the planner).
//
// Field names and units are the same on both sides. What only the wire has:
// robot_id (the DDS key), WalkPlan.seq and WalkPlan.wire_version; what only
// the planner has: nothing. Numbers are copied as they are (NaN stays NaN:
// validating values is the planner's job, it answers PLAN_INVALID_INPUT).
#pragma once

#include "safewalk.h"  // generated
#include "safewalk/planner/types.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace safewalk::client {

/// A wire enum holds a value outside its IDL definition (a wire enum is a
/// 32-bit integer: any value can arrive). The message names the field and
/// the value, e.g. "state.support.side: 7 is not a Side (0..1)".
class InvalidMessage : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// ---- wire -> planner (throw InvalidMessage for an out-of-range enum) ----
planner::RobotState from_wire(const safewalk::RobotState& in);
planner::WalkGoal from_wire(const safewalk::WalkGoal& in);
planner::CrowdObservation from_wire(const safewalk::CrowdObservation& in);
planner::Plan from_wire(const safewalk::WalkPlan& in);
/// Into an existing object (reuses its vectors' capacity).
void from_wire(const safewalk::CrowdObservation& in, planner::CrowdObservation& out);

// ---- planner -> wire ----
safewalk::RobotState to_wire(const planner::RobotState& in, const std::string& robot_id);
safewalk::WalkGoal to_wire(const planner::WalkGoal& in, const std::string& robot_id);
safewalk::CrowdObservation to_wire(const planner::CrowdObservation& in, const std::string& robot_id);
/// wire_version is set to safewalk::WIRE_VERSION.
safewalk::WalkPlan to_wire(const planner::Plan& in, const std::string& robot_id, std::uint64_t seq);
/// Into an existing object (reuses its sequences' capacity: no allocation
/// once the sizes have been seen).
void to_wire(const planner::Plan& in, const std::string& robot_id, std::uint64_t seq,
             safewalk::WalkPlan& out);

/// A plan status on the wire.
safewalk::PlanStatus to_wire(planner::PlanStatus status);

// ---- enum names (IDL spelling; "UNKNOWN(<n>)" for an out-of-range value) ----
std::string to_string(safewalk::Side side);
std::string to_string(safewalk::GoalMode mode);
std::string to_string(safewalk::PlanStatus status);
std::string to_string(safewalk::GoalFate fate);

}  // namespace safewalk::client
