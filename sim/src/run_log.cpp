#include "safewalk/sim/run_log.hpp"

#include "result_json.hpp"

#include "safewalk/obstacles/footprint.hpp"

#include <algorithm>
#include <ostream>

namespace safewalk::sim {

namespace {

using json_io::json;
using json_io::footstep_json;
using json_io::vec;
using json_io::sensor_json;

const char* reply_name(const StepRecord& r) {
  if (!r.requested) return "none";
  switch (r.reply) {
    case PlanReply::Status::Fresh: return "fresh";
    case PlanReply::Status::Stale: return "stale";
    case PlanReply::Status::Silent: return "silent";
    case PlanReply::Status::Error: return "error";
  }
  return "unknown";
}

// The nonlinear MPC's counters of a plan (planner::SqpStats, same names).
json sqp_json(const planner::SqpStats& q) {
  return {{"method", q.method},
          {"newton_iterations", q.newton_iterations},
          {"first_feasible_iteration", q.first_feasible_iteration},
          {"relaxed", q.relaxed},
          {"factorizations", q.factorizations},
          {"factorization_lower_bound", q.factorization_lower_bound},
          {"termination", q.termination},
          {"qp_ms", q.qp_ms},
          {"total_ms", q.total_ms}};
}

// A fresh plan followed from its sample 0 (not an older plan followed instead).
bool fresh_plan(const StepRecord& r) {
  return r.plan != nullptr && r.requested && r.reply == PlanReply::Status::Fresh && r.fallback_reason.empty();
}

// The followed plan's fields of a step line (nulls when none is followed)
// and its first logged samples after sample_index.
void add_plan_fields(const StepRecord& r, json& s) {
  s["sqp"] = fresh_plan(r) ? sqp_json(r.plan->sqp) : json(nullptr);
  if (r.plan == nullptr) {
    s["tau"] = nullptr;
    s["status"] = nullptr;
    s["message"] = "";
    s["collision_delay"] = nullptr;
    s["solve_ms"] = nullptr;
    s["plan_footsteps"] = json::array();
    s["horizon"] = json::array();
    return;
  }
  const planner::Plan& p = *r.plan;
  s["tau"] = p.tau;  // the period [t, t + tau] the jerk is applied for
  s["status"] = planner::to_string(p.status);
  s["message"] = p.message;
  s["plan_strategy"] = p.strategy;
  s["plan_state_seq"] = p.state_seq;
  s["collision_delay"] = p.collision_delay;
  s["collision_velocity_robot"] = p.collision_velocity_robot;
  s["collision_velocity_person"] = p.collision_velocity_person;
  s["obstacle_clearance"] = p.obstacle_clearance;
  s["solve_ms"] = p.stats.solve_ms;
  s["iterations"] = p.stats.iterations;
  s["active_set_changes"] = p.stats.active_set_changes;
  s["solves"] = p.stats.solves;
  s["plan_samples"] = p.samples.size();
  json samples = json::array();
  const int logged = r.logged_plan_samples < 0 ? static_cast<int>(p.samples.size()) : r.logged_plan_samples;
  for (int i = 1; i <= logged; ++i) {
    const std::size_t j = static_cast<std::size_t>(r.sample_index + i);
    if (j >= p.samples.size()) break;
    samples.push_back({{"t", p.samples[j].time}, {"com", vec(p.samples[j].com)},
                       {"cop", vec(p.samples[j].cop)}});
  }
  s["plan"] = samples;
  // What the plan previews, for drawing it: every footstep (footsteps[0] is
  // the plan's support foot) and the CoM of every sample from the followed one.
  json footsteps = json::array();
  for (const auto& f : p.footsteps) footsteps.push_back(footstep_json(f));
  s["plan_footsteps"] = footsteps;
  json horizon = json::array();
  for (std::size_t j = static_cast<std::size_t>(std::max(r.sample_index, 0)); j < p.samples.size(); ++j)
    horizon.push_back(vec(p.samples[j].com));
  s["horizon"] = horizon;
}

}  // namespace

std::string map_sidecar_path(const std::string& log_file) { return log_file + ".map.json"; }

void write_map_sidecar(const obstacles::ObstacleMap& map, const std::string& log_file) {
  obstacles::write_footprint_json(obstacles::obstacle_footprint(map), map_sidecar_path(log_file), map.source());
}

RunLogWriter::RunLogWriter(std::ostream& out) : out_(out) {}

void RunLogWriter::header(const Scenario& scenario, const planner::PlannerConfig& config,
                          const std::string& strategy, const std::string& driver,
                          const std::string& map_file) {
  const std::string map = map_file.empty() ? scenario.map : map_file;
  const auto& r = config.robot;
  json h = {{"type", "header"},
            {"version", kRunLogVersion},
            {"tau", config.mpc.tau},
            {"scenario", scenario.name},
            {"scenario_file", scenario.file},
            {"seed", scenario.seed},
            {"strategy", strategy},
            {"driver", driver},
            {"duration", scenario.duration},
            {"map", map.empty() ? json(nullptr) : json(map)},
            {"obstacle_radius", r.obstacle_radius},
            {"robot",
             {{"com_height", r.com_height},
              {"gravity", r.gravity},
              {"foot_length", r.foot_length},
              {"foot_width", r.foot_width},
              {"stride_W", r.stride_W},
              {"stride_L", r.stride_L},
              {"d0", r.d0},
              {"robot_radius", r.robot_radius},
              {"person_radius", r.person_radius}}},
            {"samples_per_step", config.mpc.samples_per_step},
            {"horizon_samples", config.mpc.horizon_samples},
            {"fov", config.crowd.fov},
            {"perception_range", scenario.perception.range},
            {"perception_sensor", sensor_json(scenario.perception.sensor)},
            {"timing",
             {{"step_duration_interval", config.mpc.step_duration_interval},
              {"step_rotation_interval", config.mpc.step_rotation_interval},
              {"tau_min", config.mpc.tau_min},
              {"tau_max", config.mpc.tau_max},
              {"sqp_method", planner::to_string(config.sqp.method)},
              {"sqp_warm_start", planner::to_string(config.sqp.warm_start)},
              {"sqp_tolerance", config.sqp.tolerance},
              {"sqp_max_iterations", config.sqp.max_iterations}}}};
  json goals = json::array();
  for (const auto& g : scenario.goals)
    goals.push_back({{"t", g.time},
                     {"mode", planner::to_string(g.goal.mode)},
                     {"velocity", vec(g.goal.velocity)},
                     {"position", vec(g.goal.position)},
                     {"max_speed", g.goal.max_speed}});
  h["goals"] = goals;
  // Written only when the people steer (docs/crowds.md): the checker's
  // constant-velocity check is for the inattentive crowd.
  if (scenario.crowd_model.kind != CrowdModelKind::Inattentive) h["crowd_model"] = to_string(scenario.crowd_model.kind);
  out_ << h.dump() << '\n';
}

void RunLogWriter::step(const StepRecord& r) {
  json s = {{"type", "step"},
            {"t", r.t},
            {"seq", r.seq},
            {"com", vec(r.com.position)},
            {"com_vel", vec(r.com.velocity)},
            {"com_acc", vec(r.com.acceleration)},
            {"jerk", r.jerk ? vec(*r.jerk) : json(nullptr)},
            {"cop", vec(centre_of_pressure(r.com, r.omega))},
            {"support", footstep_json(r.support)},
            {"step_elapsed", r.step_elapsed},
            {"reply", reply_name(r)},
            {"sample_index", r.sample_index}};
  add_plan_fields(r, s);
  s["wait_ms"] = r.requested ? json(r.wait_ms) : json(nullptr);
  s["period_lateness_ms"] = r.lateness_ms;
  s["fallback"] = r.fallback_reason.empty() ? json(nullptr) : json("previous_plan");
  if (!r.fallback_reason.empty()) s["fallback_reason"] = r.fallback_reason;
  s["next_footstep"] = r.next_footstep ? footstep_json(*r.next_footstep) : json(nullptr);
  json people = json::array();
  if (r.people != nullptr)
    for (const auto& p : *r.people) people.push_back(json_io::person_json(p));
  s["people"] = people;
  s["observed"] = r.observed;
  s["measured_obstacle_clearance"] = json_io::nullable(r.obstacle_clearance);
  out_ << s.dump() << '\n';
}

void RunLogWriter::event(const EventRecord& e) {
  json j = {{"type", "event"}, {"t", e.t}, {"kind", to_string(e.kind)}};
  switch (e.kind) {
    case EventKind::Failure:
      j["failure"] = to_string(e.failure);
      j["constraint"] = constraint_name(e.failure);
      j["margin"] = e.margin;
      j["detail"] = e.detail;
      if (e.clearance) j["clearance"] = *e.clearance;
      if (e.nearest) j["nearest"] = vec(*e.nearest);
      break;
    case EventKind::Collision:
      if (!e.collision) break;
      j["person_id"] = e.collision->person_id;
      j["distance"] = e.collision->contact.distance;
      j["penetration"] = -e.collision->contact.clearance;
      j["normal"] = vec(e.collision->contact.normal);
      j["robot_velocity"] = e.collision->contact.robot_velocity;
      j["person_velocity"] = e.collision->contact.person_velocity;
      j["detail"] = e.detail;
      break;
    case EventKind::Alarm:
      j["collision_delay"] = e.collision_delay;
      j["status"] = planner::to_string(e.status);
      break;
    case EventKind::GoalReached:
      j["com"] = vec(e.position);
      break;
    case EventKind::PlannerLost:
    case EventKind::PlannerBack:
      j["detail"] = e.detail;
      break;
  }
  out_ << j.dump() << '\n';
}

void RunLogWriter::summary(const Scenario& scenario, const RunResult& r) {
  json s = json_io::run_result_json(r, json_io::ResultDetail::Summary);
  s["type"] = "summary";
  s["scenario"] = scenario.name;
  // The realtime loop's liveness (0 in lockstep and in process).
  s["planner_lost"] = r.planner_lost;
  s["period_overruns"] = r.period_overruns;
  s["max_period_lateness_ms"] = r.max_period_lateness_ms;
  out_ << s.dump() << '\n';
  out_.flush();
}

}  // namespace safewalk::sim
