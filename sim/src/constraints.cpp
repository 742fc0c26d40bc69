#include "safewalk/sim/constraints.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace safewalk::sim {

const char* to_string(FailureKind kind) {
  switch (kind) {
    case FailureKind::None: return "none";
    case FailureKind::Collision: return "collision";
    case FailureKind::CopOutsideSupport: return "cop_outside_support";
    case FailureKind::ComOutsideRegion: return "com_outside_region";
    case FailureKind::StepPlacement: return "step_placement";
    case FailureKind::PlannerSilent: return "planner_silent";
    case FailureKind::InvalidPlan: return "invalid_plan";
    case FailureKind::ObstacleContact: return "obstacle_contact";
    case FailureKind::PlannerWithoutMap: return "planner_without_map";
  }
  return "unknown";
}

const char* constraint_name(FailureKind kind) {
  switch (kind) {
    case FailureKind::CopOutsideSupport: return "7.11a";
    case FailureKind::ComOutsideRegion: return "7.11b";
    case FailureKind::StepPlacement: return "7.11c";
    default: return "";
  }
}

Vec2 in_foot_frame(const Footstep& s, const Vec2& r) {
  const double c = std::cos(s.theta), sn = std::sin(s.theta);
  const Vec2 d = r - s.position;
  return Vec2(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y());  // R(theta)^T d
}

namespace {

template <class... Args>
std::string format(const char* fmt, Args... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// Box check lo <= v <= hi per axis; margin = min distance inside (negative outside).
ConstraintCheck box_check(const char* what, const Vec2& v, const Vec2& lo, const Vec2& hi,
                          double tolerance) {
  ConstraintCheck check;
  const double margins[4] = {v.x() - lo.x(), hi.x() - v.x(), v.y() - lo.y(), hi.y() - v.y()};
  check.margin = *std::min_element(margins, margins + 4);
  check.satisfied = check.margin >= -tolerance;
  if (!check.satisfied) {
    const int row = static_cast<int>(std::min_element(margins, margins + 4) - margins);
    const bool along_x = row < 2;
    check.detail = std::string(what) +
                   format(along_x ? ": forward offset %.6g m outside [%.6g, %.6g] (by %.3g m)"
                                  : ": lateral offset %.6g m outside [%.6g, %.6g] (by %.3g m)",
                          along_x ? v.x() : v.y(), along_x ? lo.x() : lo.y(),
                          along_x ? hi.x() : hi.y(), -check.margin);
  }
  return check;
}

}  // namespace

ConstraintCheck check_cop_in_support(const RobotParams& robot, const Footstep& support,
                                     const Vec2& cop, double tolerance) {
  const Vec2 half(robot.foot_length / 2.0, robot.foot_width / 2.0);  // (7.11a)
  return box_check("CoP in the support foot (7.11a)", in_foot_frame(support, cop), -half, half,
                   tolerance);
}

ConstraintCheck check_com_in_region(const RobotParams& robot, const Footstep& support,
                                    const Vec2& com, double tolerance) {
  // (7.11b): a LEFT foot carries the CoM on its right (lateral offset in
  // [-W, 0]), a RIGHT foot on its left ([0, W]).
  const double half_l = robot.stride_L / 2.0;
  const bool left = support.side == planner::Side::Left;
  const Vec2 lo(-half_l, left ? -robot.stride_W : 0.0);
  const Vec2 hi(half_l, left ? 0.0 : robot.stride_W);
  return box_check("CoM in the CoM region (7.11b)", in_foot_frame(support, com), lo, hi,
                   tolerance);
}

ConstraintCheck check_step_placement(const RobotParams& robot, const Footstep& previous,
                                     const Footstep& next, double tolerance) {
  ConstraintCheck check;
  if (next.side == previous.side) {
    check.satisfied = false;
    check.margin = -1.0;
    check.detail = std::string("feet do not alternate: a ") + planner::to_string(next.side) +
                   " foot after a " + planner::to_string(previous.side) + " foot (7.11c)";
    return check;
  }
  const double gap = robot.foot_width + robot.d0;
  const double lateral = in_foot_frame(previous, next.position).y();
  // (7.11c): after LEFT, lateral <= -(w + d0); after RIGHT, lateral >= w + d0.
  check.margin = previous.side == planner::Side::Left ? -gap - lateral : lateral - gap;
  check.satisfied = check.margin >= -tolerance;
  if (!check.satisfied) {
    check.detail = format(previous.side == planner::Side::Left
                              ? "step placement (7.11c): lateral offset %.6g m of the new foot "
                                "not <= -(w + d0) = %.6g m (by %.3g m)"
                              : "step placement (7.11c): lateral offset %.6g m of the new foot "
                                "not >= w + d0 = %.6g m (by %.3g m)",
                          lateral, previous.side == planner::Side::Left ? -gap : gap,
                          -check.margin);
  }
  return check;
}

Contact check_contact(const Vec2& com, const Vec2& com_velocity, double robot_radius,
                      const Person& person, double default_person_radius) {
  Contact contact;
  const double radius = person.radius > 0.0 ? person.radius : default_person_radius;
  const Vec2 d = person.position - com;
  contact.distance = d.norm();
  contact.clearance = contact.distance - (robot_radius + radius);
  contact.colliding = contact.clearance < 0.0;
  contact.normal = contact.distance > 0.0 ? Vec2(d / contact.distance) : Vec2(Vec2::UnitX());
  contact.robot_velocity = contact.normal.dot(com_velocity);
  contact.person_velocity = -contact.normal.dot(person.velocity);
  return contact;
}

}  // namespace safewalk::sim
