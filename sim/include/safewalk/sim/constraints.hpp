// safewalk::sim — the robot's walking constraints (7.11a-c) and collisions
// (3.5-3.7, tables 8.5-8.6), evaluated on actual states, to detect failures.
//
// Frames: the foot frame of a Footstep s is centred on s.position and rotated
// by s.theta (R(theta) of 7.12); offsets are R(theta)^T (r - s).
#pragma once

#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"

#include <cstdint>
#include <string>

namespace safewalk::sim {

using planner::Footstep;
using planner::Person;
using planner::RobotParams;
using planner::Vec2;

/// Why a run ended early. "none" = it did not.
enum class FailureKind : std::uint8_t {
  None,
  Collision,          ///< |c - m| < D_robot + D_person
  CopOutsideSupport,  ///< (7.11a) violated: the robot falls
  ComOutsideRegion,   ///< (7.11b) violated: leg kinematics
  StepPlacement,      ///< (7.11c) violated or feet not alternating
  PlannerSilent,      ///< no plan for the state within the timeout
  InvalidPlan,        ///< empty, malformed or refused plan
  ObstacleContact,    ///< the body cylinder (obstacle_radius) touches a static obstacle of the map
  PlannerWithoutMap   ///< the scenario has a map but the plans show the planner has none
};
/// "none", "collision", "cop_outside_support", "com_outside_region",
/// "step_placement", "planner_silent", "invalid_plan", "obstacle_contact",
/// "planner_without_map".
const char* to_string(FailureKind kind);
/// Equation of the thesis a kind stands for ("7.11a", ...; "" if none).
const char* constraint_name(FailureKind kind);

/// R(theta)^T (r - s.position): r in the frame of foot s (m).
Vec2 in_foot_frame(const Footstep& s, const Vec2& r);

/// Result of one constraint check. margin (m) is the smallest signed distance
/// to the constraint's boundary over its rows: >= -tolerance when satisfied.
struct ConstraintCheck {
  bool satisfied = true;
  double margin = 0.0;
  std::string detail;  ///< which row failed and the values, when not satisfied
};

/// (7.11a) the CoP lies in the support foot: |dx| <= l/2, |dy| <= w/2.
ConstraintCheck check_cop_in_support(const RobotParams& robot, const Footstep& support,
                                     const Vec2& cop, double tolerance);

/// (7.11b) the CoM lies in the CoM region of the support foot: |dx| <= L/2;
/// dy in [-W, 0] on a LEFT foot, [0, W] on a RIGHT foot.
ConstraintCheck check_com_in_region(const RobotParams& robot, const Footstep& support,
                                    const Vec2& com, double tolerance);

/// (7.11c) and alternation: `next` is the other foot than `previous`, at a
/// lateral offset (frame of `previous`) <= -(w + d0) after a LEFT foot,
/// >= w + d0 after a RIGHT foot.
ConstraintCheck check_step_placement(const RobotParams& robot, const Footstep& previous,
                                     const Footstep& next, double tolerance);

/// Robot-person contact at one instant.
struct Contact {
  bool colliding = false;         ///< distance < D_robot + D_person
  double distance = 0.0;          ///< |c - m| (m)
  double clearance = 0.0;         ///< distance - (D_robot + D_person) (m)
  Vec2 normal = Vec2::UnitX();    ///< n: unit vector from the robot to the person
  double robot_velocity = 0.0;    ///< n . c_dot (m/s; < 0: walking away)
  double person_velocity = 0.0;   ///< -n . m_dot (m/s; > 0: approaching)
};

/// The contact between the robot (CoM c, velocity c_dot, radius D_robot) and a
/// person (radius person.radius, or default_person_radius if not positive).
Contact check_contact(const Vec2& com, const Vec2& com_velocity, double robot_radius,
                      const Person& person, double default_person_radius);

}  // namespace safewalk::sim
