#include "safewalk/sim/events.hpp"

#include <utility>

namespace safewalk::sim {

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::Collision: return "collision";
    case EventKind::Failure: return "failure";
    case EventKind::Alarm: return "alarm";
    case EventKind::GoalReached: return "goal_reached";
    case EventKind::PlannerLost: return "planner_lost";
    case EventKind::PlannerBack: return "planner_back";
  }
  return "unknown";
}

namespace {

EventRecord event(double t, EventKind kind) {
  EventRecord e;
  e.t = t;
  e.kind = kind;
  return e;
}

}  // namespace

EventRecord EventRecord::collided(const CollisionInfo& hit, std::string detail) {
  EventRecord e = event(hit.time, EventKind::Collision);
  e.failure = FailureKind::Collision;
  e.collision = hit;
  e.margin = hit.contact.clearance;
  e.detail = std::move(detail);
  return e;
}

EventRecord EventRecord::failed(double t, FailureKind kind, std::string detail, double margin) {
  EventRecord e = event(t, EventKind::Failure);
  e.failure = kind;
  e.detail = std::move(detail);
  e.margin = margin;
  return e;
}

EventRecord EventRecord::obstacle_contact(double t, std::string detail, double clearance, const Vec2& nearest) {
  EventRecord e = failed(t, FailureKind::ObstacleContact, std::move(detail), clearance);
  e.clearance = clearance;
  e.nearest = nearest;
  return e;
}

EventRecord EventRecord::alarm(double t, int collision_delay, planner::PlanStatus status) {
  EventRecord e = event(t, EventKind::Alarm);
  e.collision_delay = collision_delay;
  e.status = status;
  return e;
}

EventRecord EventRecord::goal_reached(double t, const Vec2& com) {
  EventRecord e = event(t, EventKind::GoalReached);
  e.position = com;
  return e;
}

EventRecord EventRecord::planner_lost(double t, std::string detail) {
  EventRecord e = event(t, EventKind::PlannerLost);
  e.detail = std::move(detail);
  return e;
}

EventRecord EventRecord::planner_back(double t, std::string detail) {
  EventRecord e = event(t, EventKind::PlannerBack);
  e.detail = std::move(detail);
  return e;
}

}  // namespace safewalk::sim
