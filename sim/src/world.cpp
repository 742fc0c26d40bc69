#include "safewalk/sim/world.hpp"

#include "safewalk/sim/run_log.hpp"

#include "safewalk/obstacles/obstacle_query.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

namespace safewalk::sim {

namespace {

constexpr double kTimeEpsilon = 1e-9;   // s: comparisons of times built from k * tau
constexpr double kFootMatch = 1e-6;     // m, rad: "this footstep is the support foot"
constexpr double kMeanSpeedFrom = 3.0;  // s: mean speeds are measured after the start-up

std::string format_seq(const char* fmt, unsigned long long a, unsigned long long b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

bool same_foot(const Footstep& a, const Footstep& b) {
  return a.side == b.side && (a.position - b.position).norm() <= kFootMatch &&
         std::abs(a.theta - b.theta) <= kFootMatch;
}

// Index of `support` among the plan's footsteps, -1 if absent.
int find_support(const planner::Plan& plan, const Footstep& support) {
  for (std::size_t f = 0; f < plan.footsteps.size(); ++f)
    if (same_foot(plan.footsteps[f], support)) return static_cast<int>(f);
  return -1;
}

struct Verdict {
  FailureKind failure = FailureKind::None;
  std::string detail;
};

// Checks that a reply can be followed from `state` (see world.hpp, step 2).
Verdict validate_reply(const PlanReply& reply, const planner::RobotState& state,
                       const ComState& x, double match_tolerance) {
  using Status = PlanReply::Status;
  if (reply.status == Status::Silent || reply.status == Status::Error || reply.plan == nullptr)
    return {FailureKind::PlannerSilent,
            "no plan for state " + std::to_string(state.seq) +
                (reply.message.empty() ? "" : ": " + reply.message)};
  const planner::Plan& plan = *reply.plan;
  const auto k = static_cast<unsigned long long>(state.seq);
  if (reply.status == Status::Fresh && plan.state_seq != state.seq)
    return {FailureKind::InvalidPlan,
            format_seq("the plan answers state %llu, not state %llu",
                       static_cast<unsigned long long>(plan.state_seq), k)};
  if (plan.status == planner::PlanStatus::InvalidInput)
    return {FailureKind::InvalidPlan, "the planner refused the input: " + plan.message};
  if (reply.sample_index < 0 || static_cast<std::size_t>(reply.sample_index) >= plan.samples.size())
    return {FailureKind::InvalidPlan,
            format_seq("the plan has %llu samples, sample %llu is needed",
                       static_cast<unsigned long long>(plan.samples.size()),
                       static_cast<unsigned long long>(reply.sample_index)) +
                " (status " + planner::to_string(plan.status) + ")"};
  const planner::PlanSample& sample = plan.samples[static_cast<std::size_t>(reply.sample_index)];
  if (!sample.jerk.allFinite()) return {FailureKind::InvalidPlan, "the plan's jerk is not finite"};
  if (reply.status == Status::Fresh) {
    const double mismatch = std::max({(sample.com - x.position).norm(),
                                      (sample.com_velocity - x.velocity).norm(),
                                      (sample.com_acceleration - x.acceleration).norm()});
    if (!(mismatch <= match_tolerance))
      return {FailureKind::InvalidPlan, "samples[0] is not the state answered (differs by " +
                                            std::to_string(mismatch) + ")"};
    if (plan.footsteps.empty() || !same_foot(plan.footsteps[0], state.support))
      return {FailureKind::InvalidPlan, "footsteps[0] is not the support foot"};
  } else if (find_support(plan, state.support) < 0) {
    return {FailureKind::InvalidPlan, "the last plan does not contain the support foot"};
  }
  return {};
}

}  // namespace

const char* to_string(RunResult::Outcome outcome) {
  switch (outcome) {
    case RunResult::Outcome::Completed: return "completed";
    case RunResult::Outcome::Collision: return "collision";
    case RunResult::Outcome::Failure: return "failure";
  }
  return "unknown";
}

std::optional<double> RunResult::anticipation_time() const {
  if (!failed()) return std::nullopt;
  if (first_alarm_time < 0.0 || first_alarm_time > failure_time) return 0.0;
  return failure_time - first_alarm_time;
}

double omega_of(const RobotParams& robot) { return std::sqrt(robot.gravity / robot.com_height); }

std::vector<Person> perceive(const std::vector<Person>& people, const Vec2& com, double range,
                             double default_radius) {
  std::vector<Person> seen;
  for (const auto& p : people) {
    const double radius = p.radius > 0.0 ? p.radius : default_radius;
    if ((p.position - com).norm() <= range + radius) seen.push_back(p);  // (4.3)
  }
  return seen;
}

World::World(Scenario scenario, planner::PlannerConfig config, WorldOptions options,
             std::shared_ptr<const obstacles::ObstacleMap> map)
    : scenario_(std::move(scenario)),
      config_(std::move(config)),
      options_(std::move(options)),
      map_(std::move(map)) {
  const std::string where = scenario_.file.empty() ? scenario_.name : scenario_.file;
  if (!(scenario_.duration > 0.0))
    throw ScenarioError(where + ": key 'duration': expected > 0, got " +
                        std::to_string(scenario_.duration));
  if (!(config_.mpc.tau > 0.0))
    throw ScenarioError(where + ": the configuration's tau must be > 0");
  const auto& robot = config_.robot;
  const double omega = omega_of(robot);
  const ComState& x = scenario_.start_com;
  const auto cop = check_cop_in_support(robot, scenario_.start_support,
                                        centre_of_pressure(x, omega), options_.constraint_tolerance);
  if (!cop.satisfied)
    throw ScenarioError(where + ": key 'robot': the start state violates " + cop.detail);
  const auto com = check_com_in_region(robot, scenario_.start_support, x.position,
                                       options_.constraint_tolerance);
  if (!com.satisfied)
    throw ScenarioError(where + ": key 'robot': the start state violates " + com.detail);
  if (scenario_.generator) {
    scenario_.generator->robot_position = x.position;
    scenario_.generator->robot_radius = robot.robot_radius;
  }
  (void)initial_crowd(scenario_);  // throws ScenarioError on bad generator parameters
  if (!map_) map_ = load_scenario_map(scenario_, robot);  // nullptr when it names none
  if (map_ && !(robot.obstacle_radius > 0.0))
    throw ScenarioError(where + ": the configuration's robot.obstacle_radius must be > 0 with a map, got " +
                        std::to_string(robot.obstacle_radius));
}

RunResult World::run(PlanDriver& driver, RunLogWriter* log) {
  const auto& robot = config_.robot;
  const double tau = config_.mpc.tau;
  const double omega = omega_of(robot);
  const double tol = options_.constraint_tolerance;
  const auto periods =
      static_cast<std::uint64_t>(std::floor(scenario_.duration / tau + kTimeEpsilon));

  std::vector<Person> people = initial_crowd(scenario_);
  for (auto& p : people)
    if (p.radius <= 0.0) p.radius = robot.person_radius;
  RobotPlant plant(scenario_.start_com, scenario_.start_support, scenario_.start_step_elapsed, 0.0);
  RunResult result;
  if (log) log->header(scenario_, config_, options_.strategy, driver.name(), map_ ? map_->source() : "");

  // The body cylinder against the map: exact 2D distances (obstacle_query.hpp).
  std::optional<obstacles::ObstacleQuery> walls;
  if (map_) {
    obstacles::QuerySettings qs;
    qs.radius = robot.obstacle_radius;
    qs.range = options_.obstacle_range;
    walls.emplace(map_, qs);
  }
  bool planner_map_checked = false;

  std::size_t next_goal = 0;
  std::uint64_t goal_seq = 0;
  std::uint64_t crowd_seq = 0;
  const planner::WalkGoal* active_goal = nullptr;
  bool alarm_active = false;
  bool just_switched = false;
  std::optional<Vec2> com_at_3s;
  std::optional<planner::Plan> last_plan;  // the last plan followed from its sample 0
  planner::CrowdObservation observation;
  observation.position_uncertainty = scenario_.perception.position_uncertainty;
  observation.velocity_uncertainty = scenario_.perception.velocity_uncertainty;

  auto fail = [&](FailureKind kind, double t, const std::string& detail) {
    if (result.failure != FailureKind::None) return;
    result.failure = kind;
    result.failure_time = t;
    result.failure_detail = detail;
    result.outcome = kind == FailureKind::Collision ? RunResult::Outcome::Collision
                                                    : RunResult::Outcome::Failure;
  };

  for (std::uint64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * tau;
    while (next_goal < scenario_.goals.size() &&
           scenario_.goals[next_goal].time <= t + kTimeEpsilon) {
      planner::WalkGoal goal = scenario_.goals[next_goal].goal;
      goal.seq = ++goal_seq;
      driver.send_goal(goal);
      active_goal = &scenario_.goals[next_goal].goal;
      ++next_goal;
    }
    const ComState x = plant.com();
    if (!com_at_3s && t >= kMeanSpeedFrom - kTimeEpsilon) com_at_3s = x.position;
    std::vector<EventRecord> events;

    // ---- 1. the state at t: collisions, then the walking constraints ----
    const bool had_failure = result.failure != FailureKind::None;
    {
      const Person* hit = nullptr;
      Contact deepest;
      for (const auto& p : people) {
        const Contact c = check_contact(x.position, x.velocity, robot.robot_radius, p, robot.person_radius);
        if (c.colliding && (hit == nullptr || c.clearance < deepest.clearance)) {
          hit = &p;
          deepest = c;
        }
      }
      if (hit != nullptr && !result.collision) {
        result.collision = CollisionInfo{hit->id, t, deepest};
        EventRecord e;
        e.t = t;
        e.kind = "collision";
        e.failure = FailureKind::Collision;
        e.collision = result.collision;
        e.margin = deepest.clearance;
        e.detail = "person " + std::to_string(hit->id) + " within D_robot + D_person";
        events.push_back(e);
        fail(FailureKind::Collision, t, e.detail);
      }
    }
    auto constraint_failure = [&](FailureKind kind, const ConstraintCheck& check) {
      if (check.satisfied) return;
      EventRecord e;
      e.t = t;
      e.kind = "failure";
      e.failure = kind;
      e.detail = check.detail;
      e.margin = check.margin;
      events.push_back(e);
      fail(kind, t, check.detail);
    };
    // Static obstacles: the measured clearance of the body cylinder.
    std::optional<double> wall_clearance;
    double wall_axis_distance = options_.obstacle_range;
    if (walls) {
      Vec2 nearest = x.position;
      wall_axis_distance = walls->distance(x.position, &nearest);
      if (wall_axis_distance < options_.obstacle_range) {
        wall_clearance = wall_axis_distance - robot.obstacle_radius;
        if (!result.min_obstacle_clearance || *wall_clearance < *result.min_obstacle_clearance)
          result.min_obstacle_clearance = wall_clearance;
      }
      if (!had_failure && wall_clearance && *wall_clearance < -tol) {
        char detail[256];
        std::snprintf(detail, sizeof detail,
                      "the body cylinder (radius %.3g m) at (%.4f, %.4f) is %.4g m into an obstacle of the "
                      "map (nearest obstacle point (%.4f, %.4f))",
                      robot.obstacle_radius, x.position.x(), x.position.y(), -*wall_clearance, nearest.x(),
                      nearest.y());
        EventRecord e;
        e.t = t;
        e.kind = "failure";
        e.failure = FailureKind::ObstacleContact;
        e.detail = detail;
        e.margin = *wall_clearance;
        e.clearance = wall_clearance;
        e.nearest = nearest;
        events.push_back(e);
        fail(FailureKind::ObstacleContact, t, detail);
      }
    }
    if (!had_failure) {
      constraint_failure(FailureKind::CopOutsideSupport,
                         check_cop_in_support(robot, plant.support(), centre_of_pressure(x, omega), tol));
      constraint_failure(FailureKind::ComOutsideRegion,
                         check_com_in_region(robot, plant.support(), x.position, tol));
      if (just_switched)
        constraint_failure(FailureKind::StepPlacement,
                           check_step_placement(robot, plant.previous_support(), plant.support(), tol));
    }
    if (active_goal != nullptr && active_goal->mode == planner::GoalMode::Position &&
        result.goal_reached_time < 0.0 &&
        (x.position - active_goal->position).norm() <= config_.goal.position_tolerance &&
        x.velocity.norm() < config_.goal.stop_speed) {
      result.goal_reached_time = t;
      EventRecord e;
      e.t = t;
      e.kind = "goal_reached";
      e.position = x.position;
      events.push_back(e);
    }

    StepRecord record;
    record.t = t;
    record.seq = k;
    record.com = x;
    record.omega = omega;
    record.support = plant.support();
    record.step_elapsed = plant.step_elapsed();
    record.people = &people;
    record.logged_plan_samples = options_.logged_plan_samples;
    record.obstacle_clearance = wall_clearance;
    result.end_time = t;

    const bool stop_now = (result.failure != FailureKind::None && options_.stop_at_failure);
    if (stop_now || k >= periods) {
      if (log) {
        log->step(record);
        for (const auto& e : events) log->event(e);
      }
      break;
    }

    // ---- 2. perception, state, plan ----
    observation.seq = ++crowd_seq;
    observation.stamp = t;
    observation.people = perceive(people, x.position, scenario_.perception.range, robot.person_radius);
    record.observed = observation.people.size();
    driver.send_crowd(observation);

    planner::RobotState state;
    state.seq = k;
    state.stamp = t;
    state.com = x.position;
    state.com_velocity = x.velocity;
    state.com_acceleration = x.acceleration;
    state.support = plant.support();
    state.step_elapsed = plant.step_elapsed();
    const PlanReply reply = driver.request_plan(state);
    ++result.states_sent;
    record.requested = true;
    record.reply = reply.status;
    record.plan = reply.plan;
    record.sample_index = reply.sample_index;
    record.wait_ms = reply.wait_ms;

    Verdict verdict = validate_reply(reply, state, x, options_.state_match_tolerance);
    // PLAN_SOLVER_FAILURE means "follow the previous plan" (idl/safewalk.idl):
    // the robot does so, at the sample of this period, while it lasts.
    const planner::Plan* followed = reply.plan;
    int sample_index = reply.sample_index;
    if (verdict.failure == FailureKind::InvalidPlan && reply.plan != nullptr &&
        reply.plan->status == planner::PlanStatus::SolverFailure && last_plan) {
      PlanReply previous;
      previous.status = PlanReply::Status::Stale;
      previous.plan = &*last_plan;
      previous.sample_index = static_cast<int>(k - last_plan->state_seq);
      const Verdict fallback = validate_reply(previous, state, x, options_.state_match_tolerance);
      if (fallback.failure == FailureKind::None) {
        followed = &*last_plan;
        sample_index = previous.sample_index;
        record.fallback_reason = "PLAN_SOLVER_FAILURE: " + reply.plan->message;
        verdict = fallback;
      } else {
        verdict.detail += "; the previous plan cannot be followed either (" + fallback.detail + ")";
      }
    }
    // A map the planner does not know: its plans see no obstacle where the
    // world has one close to the CoM (samples[0]). Only plans the planner
    // verifies against its map count (not the emergency fallbacks).
    const auto verified = [](planner::PlanStatus st) {
      return st != planner::PlanStatus::EmergencyStop && st != planner::PlanStatus::SolverFailure &&
             st != planner::PlanStatus::InvalidInput;
    };
    if (verdict.failure == FailureKind::None && walls && !planner_map_checked &&
        reply.status == PlanReply::Status::Fresh && followed == reply.plan && verified(reply.plan->status) &&
        wall_axis_distance < options_.planner_map_check) {
      planner_map_checked = true;
      if (reply.plan->obstacle_clearance >= 0.5 * obstacles::kNoObstacleClearance) {
        char detail[320];
        std::snprintf(detail, sizeof detail,
                      "the plan for state %llu reports no obstacle in range (obstacle_clearance 1e9) but the map "
                      "'%s' has one %.3f m from the CoM: the planner has no map (start safewalk-server with "
                      "--map %s)",
                      static_cast<unsigned long long>(k), map_->source().c_str(), wall_axis_distance,
                      map_->source().c_str());
        verdict = {FailureKind::PlannerWithoutMap, detail};
      }
    }
    if (verdict.failure != FailureKind::None) {
      if (reply.status == PlanReply::Status::Fresh && reply.plan) ++result.plans_received;
      EventRecord e;
      e.t = t;
      e.kind = "failure";
      e.failure = verdict.failure;
      e.detail = verdict.detail;
      events.push_back(e);
      fail(verdict.failure, t, verdict.detail);
      if (log) {
        log->step(record);
        for (const auto& ev : events) log->event(ev);
      }
      break;
    }
    if (reply.status == PlanReply::Status::Fresh) {
      ++result.plans_received;
      result.solve_ms.push_back(reply.plan->stats.solve_ms);
      result.wait_ms.push_back(reply.wait_ms);
    }
    if (reply.status != PlanReply::Status::Fresh || followed != reply.plan) ++result.plans_stale;
    if (followed == reply.plan && sample_index == 0) last_plan = *reply.plan;  // a copy: the driver's plan changes
    const planner::Plan& plan = *followed;
    record.plan = followed;
    record.sample_index = sample_index;
    const Vec2 jerk = plan.samples[static_cast<std::size_t>(sample_index)].jerk;
    record.jerk = jerk;

    const int f = find_support(plan, plant.support());
    const Footstep* next = nullptr;
    if (f >= 0) {
      plant.set_step_duration(plan.footsteps[static_cast<std::size_t>(f)].duration);
      record.support.duration = plant.support().duration;
      if (static_cast<std::size_t>(f) + 1 < plan.footsteps.size())
        next = &plan.footsteps[static_cast<std::size_t>(f) + 1];
    }
    if (next) record.next_footstep = *next;

    // ---- 3. alarm, log, apply ----
    const int delay = plan.collision_delay >= 0 ? plan.collision_delay - sample_index : -1;
    const bool alarm = delay >= 0;
    if (alarm && !alarm_active) {
      ++result.alarms;
      if (result.first_alarm_time < 0.0) result.first_alarm_time = t;
      EventRecord e;
      e.t = t;
      e.kind = "alarm";
      e.collision_delay = delay;
      e.status = planner::to_string(plan.status);
      events.push_back(e);
    }
    alarm_active = alarm;
    if (log) {
      log->step(record);
      for (const auto& e : events) log->event(e);
    }

    const Vec2 before = plant.com().position;
    just_switched = plant.advance(jerk, tau, next) == FootEvent::Switched;
    result.distance += (plant.com().position - before).norm();
    move_crowd(people, tau);
  }

  result.final_com = plant.com();
  result.final_support = plant.support();
  result.capture_point_in_support =
      check_cop_in_support(robot, plant.support(), capture_point(plant.com(), omega), tol).satisfied;
  if (com_at_3s && result.end_time > kMeanSpeedFrom + kTimeEpsilon) {
    const double span = result.end_time - kMeanSpeedFrom;
    result.mean_speed_after_3s = (plant.com().position - *com_at_3s).norm() / span;
    result.mean_forward_speed_after_3s = (plant.com().position.x() - com_at_3s->x()) / span;
  }
  if (log) log->summary(scenario_, result);
  return result;
}

}  // namespace safewalk::sim
