#include "result_json.hpp"

#include "safewalk/sim/stats.hpp"

#include <stdexcept>
#include <string>

namespace safewalk::sim::json_io {

json vec(const Vec2& v) { return json::array({v.x(), v.y()}); }

Vec2 vec_from(const json& j) { return Vec2(j.at(0).get<double>(), j.at(1).get<double>()); }

json footstep_json(const Footstep& f) {
  return {{"x", f.position.x()},   {"y", f.position.y()},        {"theta", f.theta},
          {"side", planner::to_string(f.side)}, {"start_time", f.start_time},
          {"duration", f.duration}};
}

Footstep footstep_from(const json& j) {
  Footstep f;
  f.position = Vec2(j.at("x").get<double>(), j.at("y").get<double>());
  f.theta = j.at("theta").get<double>();
  const std::string side = j.at("side").get<std::string>();
  if (side == planner::to_string(planner::Side::Left)) {
    f.side = planner::Side::Left;
  } else if (side == planner::to_string(planner::Side::Right)) {
    f.side = planner::Side::Right;
  } else {
    throw std::invalid_argument("unknown foot side '" + side + "'");
  }
  f.start_time = j.at("start_time").get<double>();
  f.duration = j.at("duration").get<double>();
  return f;
}

json person_json(const Person& p) {
  return {{"id", p.id}, {"x", p.position.x()}, {"y", p.position.y()},
          {"vx", p.velocity.x()}, {"vy", p.velocity.y()}, {"radius", p.radius}};
}

Person person_from(const json& j) {
  Person p;
  p.id = j.at("id").get<std::uint32_t>();
  p.position = Vec2(j.at("x").get<double>(), j.at("y").get<double>());
  p.velocity = Vec2(j.at("vx").get<double>(), j.at("vy").get<double>());
  p.radius = j.at("radius").get<double>();
  return p;
}

json nullable(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

std::optional<double> nullable_from(const json& j) {
  return j.is_null() ? std::nullopt : std::optional<double>(j.get<double>());
}

json time_or_null(double t) { return t >= 0.0 ? json(t) : json(nullptr); }

double time_or_minus_one(const json& j) { return j.is_null() ? -1.0 : j.get<double>(); }

json time_stats_json(const std::vector<double>& values_ms) {
  const TimeStats s = time_stats(values_ms);
  if (s.count == 0)
    return {{"count", 0}, {"mean", nullptr}, {"p50", nullptr}, {"p90", nullptr}, {"p99", nullptr},
            {"max", nullptr}};
  return {{"count", s.count}, {"mean", s.mean}, {"p50", s.p50}, {"p90", s.p90},
          {"p99", s.p99},     {"max", s.max}};
}

RunResult::Outcome outcome_from(const std::string& name) {
  for (auto o : {RunResult::Outcome::Completed, RunResult::Outcome::Collision, RunResult::Outcome::Failure})
    if (name == to_string(o)) return o;
  throw std::invalid_argument("unknown outcome '" + name + "'");
}

FailureKind failure_from(const std::string& name) {
  for (auto k : {FailureKind::None, FailureKind::Collision, FailureKind::CopOutsideSupport,
                 FailureKind::ComOutsideRegion, FailureKind::StepPlacement,
                 FailureKind::PlannerSilent, FailureKind::InvalidPlan, FailureKind::ObstacleContact,
                 FailureKind::PlannerWithoutMap})
    if (name == to_string(k)) return k;
  throw std::invalid_argument("unknown failure kind '" + name + "'");
}

// ---- perception (the sensor's counts and coverage, perception.hpp) ----
json perception_stats_json(const PerceptionStats& s) {
  return {{"observations", s.observations}, {"reported", s.reported},
          {"occluded", s.occluded},         {"missed", s.missed},
          {"pairs", s.pairs},               {"covered_pairs", s.covered_pairs},
          {"samples", s.samples},           {"covered_samples", s.covered_samples},
          {"max_error", s.max_error},       {"coverage", nullable(s.coverage())},
          {"sample_coverage", nullable(s.sample_coverage())}};
}

PerceptionStats perception_stats_from(const json& j) {
  PerceptionStats s;
  s.observations = j.at("observations").get<std::uint64_t>();
  s.reported = j.at("reported").get<std::uint64_t>();
  s.occluded = j.at("occluded").get<std::uint64_t>();
  s.missed = j.at("missed").get<std::uint64_t>();
  s.pairs = j.at("pairs").get<std::uint64_t>();
  s.covered_pairs = j.at("covered_pairs").get<std::uint64_t>();
  s.samples = j.at("samples").get<std::uint64_t>();
  s.covered_samples = j.at("covered_samples").get<std::uint64_t>();
  s.max_error = j.at("max_error").get<double>();
  return s;
}
json sensor_json(const SensorModel& m) {
  return {{"position_noise", m.position_noise},     {"velocity_noise", m.velocity_noise},
          {"miss_probability", m.miss_probability}, {"miss_periods", m.miss_periods},
          {"latency", m.latency},                   {"occlusion", to_string(m.occlusion)},
          {"occlusion_rays", m.occlusion_rays},     {"occlusion_fraction", m.occlusion_fraction}};
}

SensorModel sensor_from(const json& j) {
  SensorModel m;
  m.position_noise = j.at("position_noise").get<double>();
  m.velocity_noise = j.at("velocity_noise").get<double>();
  m.miss_probability = j.at("miss_probability").get<double>();
  m.miss_periods = j.at("miss_periods").get<int>();
  m.latency = j.at("latency").get<double>();
  const std::string name = j.at("occlusion").get<std::string>();
  const auto occlusion = occlusion_from(name);
  if (!occlusion) throw std::invalid_argument("unknown occlusion '" + name + "' (none, people, walls, all)");
  m.occlusion = *occlusion;
  m.occlusion_rays = j.at("occlusion_rays").get<int>();
  m.occlusion_fraction = j.at("occlusion_fraction").get<double>();
  return m;
}
// ---- end perception ----

namespace {

json collision_json(const CollisionInfo& hit, ResultDetail detail) {
  const Contact& c = hit.contact;
  json j = {{"person_id", hit.person_id},
            {"t", hit.time},
            {"robot_velocity", c.robot_velocity},
            {"person_velocity", c.person_velocity}};
  if (detail == ResultDetail::Full) {
    j["distance"] = c.distance;
    j["clearance"] = c.clearance;
    j["normal"] = vec(c.normal);
  }
  return j;
}

CollisionInfo collision_from(const json& j) {
  CollisionInfo hit;
  hit.person_id = j.at("person_id").get<std::uint32_t>();
  hit.time = j.at("t").get<double>();
  hit.contact.colliding = true;
  hit.contact.robot_velocity = j.at("robot_velocity").get<double>();
  hit.contact.person_velocity = j.at("person_velocity").get<double>();
  hit.contact.distance = j.at("distance").get<double>();
  hit.contact.clearance = j.at("clearance").get<double>();
  hit.contact.normal = vec_from(j.at("normal"));
  return hit;
}

}  // namespace

json run_result_json(const RunResult& r, ResultDetail detail) {
  json j = {{"outcome", to_string(r.outcome)},
            {"failure", to_string(r.failure)},
            {"failure_detail", r.failure_detail},
            {"failure_time", time_or_null(r.failure_time)},
            {"end_time", r.end_time},
            {"distance", r.distance},
            {"final_com", vec(r.final_com.position)},
            {"final_com_vel", vec(r.final_com.velocity)},
            {"mean_speed_after_3s", nullable(r.mean_speed_after_3s)},
            {"mean_forward_speed_after_3s", nullable(r.mean_forward_speed_after_3s)},
            {"failures", r.failed() ? 1 : 0},
            {"collisions", r.collision ? 1 : 0},
            {"alarms", r.alarms},
            {"first_alarm_time", time_or_null(r.first_alarm_time)},
            {"anticipation_time", nullable(r.anticipation_time())},
            {"goal_reached_time", time_or_null(r.goal_reached_time)},
            {"position_goal", r.position_goal},
            {"goal_reached", r.position_goal ? json(r.goal_reached() ? 1 : 0) : json(nullptr)},
            {"progress", nullable(r.progress)},
            {"min_person_clearance", nullable(r.min_person_clearance)},
            {"comfort_time", r.comfort_time},
            {"jerk_squared_integral", r.jerk_squared_integral},
            {"min_obstacle_clearance", nullable(r.min_obstacle_clearance)},
            {"capture_point_in_support", r.capture_point_in_support},
            {"states_sent", r.states_sent},
            {"plans_received", r.plans_received},
            {"plans_stale", r.plans_stale},
            {"solve_ms", time_stats_json(r.solve_ms)},
            {"wait_ms", time_stats_json(r.wait_ms)},
            {"solves_max", r.solves_max},
            {"iterations_max", r.iterations_max},
            {"changes_max", r.changes_max},
            {"period_iterations_max", r.period_iterations_max},
            {"period_changes_max", r.period_changes_max},
            {"sqp_iterations_max", r.sqp_iterations_max},
            {"sqp_first_feasible_max", r.sqp_first_feasible_max},
            {"sqp_relaxed", r.sqp_relaxed},
            {"sqp_factorizations_p50", nullable(r.sqp_factorizations_p50)},
            {"plan_tau_min", nullable(r.plan_tau_min)},
            {"plan_tau_max", nullable(r.plan_tau_max)},
            {"collision", r.collision ? collision_json(*r.collision, detail) : json(nullptr)},
            {"perception", perception_stats_json(r.perception)}};
  if (detail == ResultDetail::Full) {
    j["solve_ms_per_plan"] = r.solve_ms;
    j["wait_ms_per_plan"] = r.wait_ms;
    j["final_com_acc"] = vec(r.final_com.acceleration);
    j["final_support"] = footstep_json(r.final_support);
  }
  return j;
}

RunResult run_result_from_json(const json& j) {
  RunResult r;
  r.outcome = outcome_from(j.at("outcome").get<std::string>());
  r.failure = failure_from(j.at("failure").get<std::string>());
  r.failure_detail = j.at("failure_detail").get<std::string>();
  r.failure_time = time_or_minus_one(j.at("failure_time"));
  r.end_time = j.at("end_time").get<double>();
  r.first_alarm_time = time_or_minus_one(j.at("first_alarm_time"));
  r.alarms = j.at("alarms").get<int>();
  if (const json& c = j.at("collision"); !c.is_null()) r.collision = collision_from(c);
  r.goal_reached_time = time_or_minus_one(j.at("goal_reached_time"));
  r.min_obstacle_clearance = nullable_from(j.at("min_obstacle_clearance"));
  r.position_goal = j.at("position_goal").get<bool>();
  r.progress = nullable_from(j.at("progress"));
  r.min_person_clearance = nullable_from(j.at("min_person_clearance"));
  r.comfort_time = j.at("comfort_time").get<double>();
  r.jerk_squared_integral = j.at("jerk_squared_integral").get<double>();
  r.states_sent = j.at("states_sent").get<std::uint64_t>();
  r.plans_received = j.at("plans_received").get<std::uint64_t>();
  r.plans_stale = j.at("plans_stale").get<std::uint64_t>();
  r.solve_ms = j.at("solve_ms_per_plan").get<std::vector<double>>();
  r.wait_ms = j.at("wait_ms_per_plan").get<std::vector<double>>();
  r.solves_max = j.at("solves_max").get<std::uint32_t>();
  r.iterations_max = j.at("iterations_max").get<std::uint32_t>();
  r.changes_max = j.at("changes_max").get<std::uint32_t>();
  r.period_iterations_max = j.value("period_iterations_max", std::uint32_t{0});
  r.period_changes_max = j.value("period_changes_max", std::uint32_t{0});
  r.sqp_iterations_max = j.value("sqp_iterations_max", std::uint32_t{0});
  r.sqp_first_feasible_max = j.value("sqp_first_feasible_max", std::int32_t{-1});
  r.sqp_relaxed = j.value("sqp_relaxed", std::uint64_t{0});
  if (j.contains("sqp_factorizations_p50")) r.sqp_factorizations_p50 = nullable_from(j.at("sqp_factorizations_p50"));
  if (j.contains("plan_tau_min")) r.plan_tau_min = nullable_from(j.at("plan_tau_min"));
  if (j.contains("plan_tau_max")) r.plan_tau_max = nullable_from(j.at("plan_tau_max"));
  r.distance = j.at("distance").get<double>();
  r.mean_speed_after_3s = nullable_from(j.at("mean_speed_after_3s"));
  r.mean_forward_speed_after_3s = nullable_from(j.at("mean_forward_speed_after_3s"));
  r.final_com.position = vec_from(j.at("final_com"));
  r.final_com.velocity = vec_from(j.at("final_com_vel"));
  r.final_com.acceleration = vec_from(j.at("final_com_acc"));
  r.final_support = footstep_from(j.at("final_support"));
  r.capture_point_in_support = j.at("capture_point_in_support").get<bool>();
  if (j.contains("perception")) r.perception = perception_stats_from(j.at("perception"));
  return r;
}

}  // namespace safewalk::sim::json_io
