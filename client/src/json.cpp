// safewalk::client — JSON encoding of the wire types.
#include "safewalk/client/json.hpp"

#include "safewalk/client/convert.hpp"

#include <cmath>

namespace safewalk::client {

namespace {

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

template <class T>
nlohmann::json array(const std::vector<T>& items) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& item : items) out.push_back(to_json(item));
  return out;
}

}  // namespace

nlohmann::json to_json(const safewalk::Vec2& v) { return {{"x", number(v.x())}, {"y", number(v.y())}}; }

nlohmann::json to_json(const safewalk::Footstep& f) {
  return {{"position", to_json(f.position())}, {"theta", number(f.theta())},
          {"side", to_string(f.side())},       {"start_time", number(f.start_time())},
          {"duration", number(f.duration())}};
}

nlohmann::json to_json(const safewalk::Person& p) {
  return {{"id", p.id()},
          {"position", to_json(p.position())},
          {"velocity", to_json(p.velocity())},
          {"radius", number(p.radius())}};
}

nlohmann::json to_json(const safewalk::PlanSample& s) {
  return {{"time", number(s.time())},
          {"com", to_json(s.com())},
          {"com_velocity", to_json(s.com_velocity())},
          {"com_acceleration", to_json(s.com_acceleration())},
          {"cop", to_json(s.cop())},
          {"jerk", to_json(s.jerk())}};
}

nlohmann::json to_json(const safewalk::SolveStats& s) {
  return {{"solve_ms", number(s.solve_ms())},
          {"iterations", s.iterations()},
          {"active_set_changes", s.active_set_changes()},
          {"levels", s.levels()},
          {"solves", s.solves()},
          {"iterations_max", s.iterations_max()},
          {"active_set_changes_max", s.active_set_changes_max()}};
}

nlohmann::json to_json(const safewalk::RobotState& s) {
  return {{"robot_id", s.robot_id()},
          {"seq", s.seq()},
          {"stamp", number(s.stamp())},
          {"com", to_json(s.com())},
          {"com_velocity", to_json(s.com_velocity())},
          {"com_acceleration", to_json(s.com_acceleration())},
          {"support", to_json(s.support())},
          {"step_elapsed", number(s.step_elapsed())}};
}

nlohmann::json to_json(const safewalk::CrowdObservation& c) {
  return {{"robot_id", c.robot_id()},
          {"seq", c.seq()},
          {"stamp", number(c.stamp())},
          {"position_uncertainty", number(c.position_uncertainty())},
          {"velocity_uncertainty", number(c.velocity_uncertainty())},
          {"people", array(c.people())}};
}

nlohmann::json to_json(const safewalk::WalkGoal& g) {
  return {{"robot_id", g.robot_id()},
          {"seq", g.seq()},
          {"mode", to_string(g.mode())},
          {"velocity", to_json(g.velocity())},
          {"position", to_json(g.position())},
          {"max_speed", number(g.max_speed())}};
}

nlohmann::json to_json(const safewalk::WalkPlan& p) {
  return {{"robot_id", p.robot_id()},
          {"seq", p.seq()},
          {"state_seq", p.state_seq()},
          {"stamp", number(p.stamp())},
          {"status", to_string(p.status())},
          {"message", p.message()},
          {"collision_delay", p.collision_delay()},
          {"collision_velocity_robot", number(p.collision_velocity_robot())},
          {"collision_velocity_person", number(p.collision_velocity_person())},
          {"wire_version", p.wire_version()},
          {"strategy", p.strategy()},
          {"tau", number(p.tau())},
          {"obstacle_clearance", number(p.obstacle_clearance())},
          {"samples", array(p.samples())},
          {"footsteps", array(p.footsteps())},
          {"stats", to_json(p.stats())},
          {"goal_seq", p.goal_seq()},
          {"goal_fate", to_string(p.goal_fate())},
          {"goal_message", p.goal_message()}};
}

nlohmann::json to_json(const safewalk::ServerDiagnostics& d) {
  return {{"robot_id", d.robot_id()},
          {"seq", d.seq()},
          {"version", d.version()},
          {"wire_version", d.wire_version()},
          {"strategy", d.strategy()},
          {"uptime", number(d.uptime())},
          {"plans", d.plans()},
          {"states", d.states()},
          {"states_refused", d.states_refused()},
          {"goals", d.goals()},
          {"goals_refused", d.goals_refused()},
          {"crowds", d.crowds()},
          {"crowds_refused", d.crowds_refused()},
          {"inputs_skipped", d.inputs_skipped()},
          {"solver_failures", d.solver_failures()},
          {"window", number(d.window())},
          {"window_plans", d.window_plans()},
          {"solve_ms_p50", number(d.solve_ms_p50())},
          {"solve_ms_p99", number(d.solve_ms_p99())},
          {"solve_ms_max", number(d.solve_ms_max())},
          {"last_status", to_string(d.last_status())},
          {"last_message", d.last_message()}};
}

}  // namespace safewalk::client
