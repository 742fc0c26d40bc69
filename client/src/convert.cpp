// safewalk::client — wire <-> planner conversions (field by field).
#include "safewalk/client/convert.hpp"

namespace safewalk::client {

namespace {

planner::Vec2 from(const safewalk::Vec2& v) { return planner::Vec2(v.x(), v.y()); }

safewalk::Vec2 to(const planner::Vec2& v) {
  safewalk::Vec2 out;
  out.x(v.x());
  out.y(v.y());
  return out;
}

void to(const planner::Vec2& v, safewalk::Vec2& out) {
  out.x(v.x());
  out.y(v.y());
}

std::string out_of_range(const char* field, std::uint32_t value, const char* type, int last) {
  return std::string(field) + ": " + std::to_string(value) + " is not a " + type + " (0.." +
         std::to_string(last) + ")";
}

planner::Side from(safewalk::Side s, const char* field) {
  switch (s) {
    case safewalk::SIDE_LEFT: return planner::Side::Left;
    case safewalk::SIDE_RIGHT: return planner::Side::Right;
  }
  throw InvalidMessage(out_of_range(field, static_cast<std::uint32_t>(s), "Side", 1));
}

safewalk::Side to(planner::Side s) { return s == planner::Side::Left ? safewalk::SIDE_LEFT : safewalk::SIDE_RIGHT; }

planner::PlanStatus from(safewalk::PlanStatus s) {
  switch (s) {
    case safewalk::PLAN_WALKING: return planner::PlanStatus::Walking;
    case safewalk::PLAN_STOPPING: return planner::PlanStatus::Stopping;
    case safewalk::PLAN_EMERGENCY_STOP: return planner::PlanStatus::EmergencyStop;
    case safewalk::PLAN_COLLISION_MITIGATION: return planner::PlanStatus::CollisionMitigation;
    case safewalk::PLAN_INVALID_INPUT: return planner::PlanStatus::InvalidInput;
    case safewalk::PLAN_NO_GOAL: return planner::PlanStatus::NoGoal;
    case safewalk::PLAN_SOLVER_FAILURE: return planner::PlanStatus::SolverFailure;
    case safewalk::PLAN_GOAL_REACHED: return planner::PlanStatus::GoalReached;
  }
  throw InvalidMessage(out_of_range("plan.status", static_cast<std::uint32_t>(s), "PlanStatus", 7));
}

safewalk::PlanStatus to(planner::PlanStatus s) {
  switch (s) {
    case planner::PlanStatus::Walking: return safewalk::PLAN_WALKING;
    case planner::PlanStatus::Stopping: return safewalk::PLAN_STOPPING;
    case planner::PlanStatus::EmergencyStop: return safewalk::PLAN_EMERGENCY_STOP;
    case planner::PlanStatus::CollisionMitigation: return safewalk::PLAN_COLLISION_MITIGATION;
    case planner::PlanStatus::InvalidInput: return safewalk::PLAN_INVALID_INPUT;
    case planner::PlanStatus::NoGoal: return safewalk::PLAN_NO_GOAL;
    case planner::PlanStatus::SolverFailure: return safewalk::PLAN_SOLVER_FAILURE;
    case planner::PlanStatus::GoalReached: return safewalk::PLAN_GOAL_REACHED;
  }
  return safewalk::PLAN_SOLVER_FAILURE;
}

planner::GoalFate from(safewalk::GoalFate f) {
  switch (f) {
    case safewalk::GOAL_NONE: return planner::GoalFate::None;
    case safewalk::GOAL_ACCEPTED: return planner::GoalFate::Accepted;
    case safewalk::GOAL_REFUSED: return planner::GoalFate::Refused;
  }
  throw InvalidMessage(out_of_range("plan.goal_fate", static_cast<std::uint32_t>(f), "GoalFate", 2));
}

safewalk::GoalFate to(planner::GoalFate f) {
  switch (f) {
    case planner::GoalFate::None: return safewalk::GOAL_NONE;
    case planner::GoalFate::Accepted: return safewalk::GOAL_ACCEPTED;
    case planner::GoalFate::Refused: return safewalk::GOAL_REFUSED;
  }
  return safewalk::GOAL_NONE;
}

planner::Footstep from(const safewalk::Footstep& f, const char* field) {
  planner::Footstep out;
  out.position = from(f.position());
  out.theta = f.theta();
  out.side = from(f.side(), field);
  out.start_time = f.start_time();
  out.duration = f.duration();
  return out;
}

void to(const planner::Footstep& f, safewalk::Footstep& out) {
  to(f.position, out.position());
  out.theta(f.theta);
  out.side(to(f.side));
  out.start_time(f.start_time);
  out.duration(f.duration);
}

void to(const planner::PlanSample& s, safewalk::PlanSample& out) {
  out.time(s.time);
  to(s.com, out.com());
  to(s.com_velocity, out.com_velocity());
  to(s.com_acceleration, out.com_acceleration());
  to(s.cop, out.cop());
  to(s.jerk, out.jerk());
}

planner::PlanSample from(const safewalk::PlanSample& s) {
  planner::PlanSample out;
  out.time = s.time();
  out.com = from(s.com());
  out.com_velocity = from(s.com_velocity());
  out.com_acceleration = from(s.com_acceleration());
  out.cop = from(s.cop());
  out.jerk = from(s.jerk());
  return out;
}

std::string unknown(std::uint32_t value) { return "UNKNOWN(" + std::to_string(value) + ")"; }

}  // namespace

// ---- wire -> planner ----------------------------------------------------------

planner::RobotState from_wire(const safewalk::RobotState& in) {
  planner::RobotState out;
  out.seq = in.seq();
  out.stamp = in.stamp();
  out.com = from(in.com());
  out.com_velocity = from(in.com_velocity());
  out.com_acceleration = from(in.com_acceleration());
  out.support = from(in.support(), "state.support.side");
  out.step_elapsed = in.step_elapsed();
  return out;
}

planner::WalkGoal from_wire(const safewalk::WalkGoal& in) {
  planner::WalkGoal out;
  out.seq = in.seq();
  switch (in.mode()) {
    case safewalk::GOAL_VELOCITY: out.mode = planner::GoalMode::Velocity; break;
    case safewalk::GOAL_POSITION: out.mode = planner::GoalMode::Position; break;
    case safewalk::GOAL_STOP: out.mode = planner::GoalMode::Stop; break;
    default:
      throw InvalidMessage(out_of_range("goal.mode", static_cast<std::uint32_t>(in.mode()), "GoalMode", 2));
  }
  out.velocity = from(in.velocity());
  out.position = from(in.position());
  out.max_speed = in.max_speed();
  return out;
}

void from_wire(const safewalk::CrowdObservation& in, planner::CrowdObservation& out) {
  out.seq = in.seq();
  out.stamp = in.stamp();
  out.position_uncertainty = in.position_uncertainty();
  out.velocity_uncertainty = in.velocity_uncertainty();
  out.people.resize(in.people().size());
  for (std::size_t i = 0; i < in.people().size(); ++i) {
    const safewalk::Person& p = in.people()[i];
    planner::Person& q = out.people[i];
    q.id = p.id();
    q.position = from(p.position());
    q.velocity = from(p.velocity());
    q.radius = p.radius();
  }
}

planner::CrowdObservation from_wire(const safewalk::CrowdObservation& in) {
  planner::CrowdObservation out;
  from_wire(in, out);
  return out;
}

planner::Plan from_wire(const safewalk::WalkPlan& in) {
  planner::Plan out;
  out.state_seq = in.state_seq();
  out.stamp = in.stamp();
  out.status = from(in.status());
  out.message = in.message();
  out.collision_delay = in.collision_delay();
  out.collision_velocity_robot = in.collision_velocity_robot();
  out.collision_velocity_person = in.collision_velocity_person();
  out.strategy = in.strategy();
  out.tau = in.tau();
  out.obstacle_clearance = in.obstacle_clearance();
  out.samples.reserve(in.samples().size());
  for (const auto& s : in.samples()) out.samples.push_back(from(s));
  out.footsteps.reserve(in.footsteps().size());
  for (const auto& f : in.footsteps()) out.footsteps.push_back(from(f, "plan.footsteps.side"));
  out.stats.solve_ms = in.stats().solve_ms();
  out.stats.iterations = in.stats().iterations();
  out.stats.active_set_changes = in.stats().active_set_changes();
  out.stats.levels = in.stats().levels();
  out.stats.solves = in.stats().solves();
  out.stats.iterations_max = in.stats().iterations_max();
  out.stats.active_set_changes_max = in.stats().active_set_changes_max();
  const safewalk::SqpStats& q = in.sqp();
  out.sqp.method = q.method();
  out.sqp.newton_iterations = q.newton_iterations();
  out.sqp.first_feasible_iteration = q.first_feasible_iteration();
  out.sqp.relaxed = q.relaxed();
  out.sqp.factorizations = q.factorizations();
  out.sqp.factorization_lower_bound = q.factorization_lower_bound();
  out.sqp.termination = q.termination();
  out.sqp.qp_ms = q.qp_ms();
  out.sqp.total_ms = q.total_ms();
  out.goal_seq = in.goal_seq();
  out.goal_fate = from(in.goal_fate());
  out.goal_message = in.goal_message();
  out.stop_samples.reserve(in.stop_samples().size());
  for (const auto& s : in.stop_samples()) out.stop_samples.push_back(from(s));
  out.stop_footsteps.reserve(in.stop_footsteps().size());
  for (const auto& f : in.stop_footsteps()) out.stop_footsteps.push_back(from(f, "plan.stop_footsteps.side"));
  return out;
}

// ---- planner -> wire ----------------------------------------------------------

safewalk::RobotState to_wire(const planner::RobotState& in, const std::string& robot_id) {
  safewalk::RobotState out;
  out.robot_id(robot_id);
  out.seq(in.seq);
  out.stamp(in.stamp);
  to(in.com, out.com());
  to(in.com_velocity, out.com_velocity());
  to(in.com_acceleration, out.com_acceleration());
  to(in.support, out.support());
  out.step_elapsed(in.step_elapsed);
  return out;
}

safewalk::WalkGoal to_wire(const planner::WalkGoal& in, const std::string& robot_id) {
  safewalk::WalkGoal out;
  out.robot_id(robot_id);
  out.seq(in.seq);
  switch (in.mode) {
    case planner::GoalMode::Velocity: out.mode(safewalk::GOAL_VELOCITY); break;
    case planner::GoalMode::Position: out.mode(safewalk::GOAL_POSITION); break;
    case planner::GoalMode::Stop: out.mode(safewalk::GOAL_STOP); break;
  }
  out.velocity(to(in.velocity));
  out.position(to(in.position));
  out.max_speed(in.max_speed);
  return out;
}

safewalk::CrowdObservation to_wire(const planner::CrowdObservation& in, const std::string& robot_id) {
  safewalk::CrowdObservation out;
  out.robot_id(robot_id);
  out.seq(in.seq);
  out.stamp(in.stamp);
  out.position_uncertainty(in.position_uncertainty);
  out.velocity_uncertainty(in.velocity_uncertainty);
  out.people().resize(in.people.size());
  for (std::size_t i = 0; i < in.people.size(); ++i) {
    const planner::Person& p = in.people[i];
    safewalk::Person& q = out.people()[i];
    q.id(p.id);
    to(p.position, q.position());
    to(p.velocity, q.velocity());
    q.radius(p.radius);
  }
  return out;
}

void to_wire(const planner::Plan& in, const std::string& robot_id, std::uint64_t seq,
             safewalk::WalkPlan& out) {
  out.robot_id(robot_id);
  out.seq(seq);
  out.state_seq(in.state_seq);
  out.stamp(in.stamp);
  out.status(to(in.status));
  out.message(in.message);
  out.collision_delay(in.collision_delay);
  out.collision_velocity_robot(in.collision_velocity_robot);
  out.collision_velocity_person(in.collision_velocity_person);
  out.wire_version(safewalk::WIRE_VERSION);
  out.strategy(in.strategy);
  out.tau(in.tau);
  out.obstacle_clearance(in.obstacle_clearance);
  out.samples().resize(in.samples.size());
  for (std::size_t i = 0; i < in.samples.size(); ++i) to(in.samples[i], out.samples()[i]);
  out.footsteps().resize(in.footsteps.size());
  for (std::size_t i = 0; i < in.footsteps.size(); ++i) to(in.footsteps[i], out.footsteps()[i]);
  out.stats().solve_ms(in.stats.solve_ms);
  out.stats().iterations(in.stats.iterations);
  out.stats().active_set_changes(in.stats.active_set_changes);
  out.stats().levels(in.stats.levels);
  out.stats().solves(in.stats.solves);
  out.stats().iterations_max(in.stats.iterations_max);
  out.stats().active_set_changes_max(in.stats.active_set_changes_max);
  safewalk::SqpStats& q = out.sqp();
  q.method(in.sqp.method);
  q.newton_iterations(in.sqp.newton_iterations);
  q.first_feasible_iteration(in.sqp.first_feasible_iteration);
  q.relaxed(in.sqp.relaxed);
  q.factorizations(in.sqp.factorizations);
  q.factorization_lower_bound(in.sqp.factorization_lower_bound);
  q.termination(in.sqp.termination);
  q.qp_ms(in.sqp.qp_ms);
  q.total_ms(in.sqp.total_ms);
  out.goal_seq(in.goal_seq);
  out.goal_fate(to(in.goal_fate));
  out.goal_message(in.goal_message);
  out.stop_samples().resize(in.stop_samples.size());
  for (std::size_t i = 0; i < in.stop_samples.size(); ++i) to(in.stop_samples[i], out.stop_samples()[i]);
  out.stop_footsteps().resize(in.stop_footsteps.size());
  for (std::size_t i = 0; i < in.stop_footsteps.size(); ++i) to(in.stop_footsteps[i], out.stop_footsteps()[i]);
}

safewalk::WalkPlan to_wire(const planner::Plan& in, const std::string& robot_id, std::uint64_t seq) {
  safewalk::WalkPlan out;
  to_wire(in, robot_id, seq, out);
  return out;
}

safewalk::PlanStatus to_wire(planner::PlanStatus status) { return to(status); }

// ---- enum names ---------------------------------------------------------------

std::string to_string(safewalk::Side side) {
  switch (side) {
    case safewalk::SIDE_LEFT: return "SIDE_LEFT";
    case safewalk::SIDE_RIGHT: return "SIDE_RIGHT";
  }
  return unknown(static_cast<std::uint32_t>(side));
}

std::string to_string(safewalk::GoalMode mode) {
  switch (mode) {
    case safewalk::GOAL_VELOCITY: return "GOAL_VELOCITY";
    case safewalk::GOAL_POSITION: return "GOAL_POSITION";
    case safewalk::GOAL_STOP: return "GOAL_STOP";
  }
  return unknown(static_cast<std::uint32_t>(mode));
}

std::string to_string(safewalk::GoalFate fate) {
  try {
    return planner::to_string(from(fate));
  } catch (const InvalidMessage&) {
    return unknown(static_cast<std::uint32_t>(fate));
  }
}

std::string to_string(safewalk::PlanStatus status) {
  try {
    return planner::to_string(from(status));
  } catch (const InvalidMessage&) {
    return unknown(static_cast<std::uint32_t>(status));
  }
}

}  // namespace safewalk::client
