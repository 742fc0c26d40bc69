#include "world_run.hpp"

#include "safewalk/sim/stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

namespace safewalk::sim {

namespace {

constexpr double kTimeEpsilon = 1e-9;   // s: comparisons of times built from periods of tau
constexpr double kMeanSpeedFrom = 3.0;  // s: mean speeds are measured after the start-up
constexpr std::size_t kObstacleDetailChars = 256;  // room for the obstacle contact's detail
constexpr std::size_t kMapDetailChars = 320;       // room for the planner-without-map detail (two paths)

// Plans the planner verifies against its map (not the emergency fallbacks).
bool verified(planner::PlanStatus status) {
  return status != planner::PlanStatus::EmergencyStop && status != planner::PlanStatus::SolverFailure &&
         status != planner::PlanStatus::InvalidInput;
}

}  // namespace

WorldRun::WorldRun(const Scenario& scenario, const planner::PlannerConfig& config, const WorldOptions& options,
                   const std::shared_ptr<const obstacles::ObstacleMap>& map, PlanDriver& driver,
                   RunLogWriter* log)
    : scenario_(scenario),
      config_(config),
      options_(options),
      map_(map),
      driver_(driver),
      log_(log),
      robot_(config.robot),
      omega_(omega_of(config.robot)),
      tol_(options.constraint_tolerance),
      clock_(config.mpc.tau),
      plant_(scenario.start_com, scenario.start_support, scenario.start_step_elapsed, 0.0),
      sensor_(make_sensor()),
      metrics_(config.robot.robot_radius, config.robot.person_radius, config.crowd.comfort_distance) {
  std::vector<std::uint32_t> groups;
  people_ = initial_crowd(scenario, &groups);
  for (auto& p : people_)
    if (p.radius <= 0.0) p.radius = robot_.person_radius;
  crowd_model_ = make_crowd_model(scenario.crowd_model, agents_of(people_, groups), map_);
  if (map_) {
    obstacles::QuerySettings qs;
    qs.radius = robot_.obstacle_radius;
    qs.range = options_.obstacle_range;
    walls_.emplace(map_, qs);
  }
  observation_.position_uncertainty = scenario_.perception.position_uncertainty;
  observation_.velocity_uncertainty = scenario_.perception.velocity_uncertainty;
}

// The run's sensor (perception.hpp), with the D_p, D_v the planner uses for
// its observations: theirs when given, else the configuration's.
Sensor WorldRun::make_sensor() const {
  const PerceptionParams& perception = scenario_.perception;
  const double dp = perception.position_uncertainty >= 0.0 ? perception.position_uncertainty
                                                           : config_.crowd.position_uncertainty;
  const double dv = perception.velocity_uncertainty >= 0.0 ? perception.velocity_uncertainty
                                                           : config_.crowd.velocity_uncertainty;
  return Sensor(perception, scenario_.seed, robot_.person_radius, map_, dp, dv,
                config_.mpc.horizon_samples);
}

RunResult WorldRun::run() {
  if (log_) log_->header(scenario_, config_, options_.strategy, driver_.name(), map_ ? map_->source() : "");
  for (std::uint64_t k = 0;; ++k) {
    const double t = clock_.now();
    send_due_goals(t);
    Period p = observe(k, t);
    if (ends()) {
      log_period(p);
      break;
    }
    const std::optional<Guidance> g = exchange(p);
    if (!g) {
      log_period(p);
      break;
    }
    raise_alarm(p, *g);
    log_period(p);
    apply(*g);
  }
  return finish();
}

void WorldRun::report(Period& p, EventRecord e) {
  if (result_.failure == FailureKind::None && e.failure != FailureKind::None) {
    result_.failure = e.failure;
    result_.failure_time = e.t;
    result_.failure_detail = e.detail;
    result_.outcome = e.failure == FailureKind::Collision ? RunResult::Outcome::Collision
                                                          : RunResult::Outcome::Failure;
  }
  p.events.push_back(std::move(e));
}

// ---- observe and check -------------------------------------------------------

void WorldRun::send_due_goals(double t) {
  while (next_goal_ < scenario_.goals.size() && scenario_.goals[next_goal_].time <= t + kTimeEpsilon) {
    planner::WalkGoal goal = scenario_.goals[next_goal_].goal;
    goal.seq = ++goal_seq_;
    driver_.send_goal(goal);
    active_goal_ = &scenario_.goals[next_goal_].goal;
    ++next_goal_;
  }
}

WorldRun::Period WorldRun::observe(std::uint64_t k, double t) {
  Period p;
  p.k = k;
  p.t = t;
  p.x = plant_.com();
  if (!com_at_3s_ && t >= kMeanSpeedFrom - kTimeEpsilon) com_at_3s_ = p.x.position;
  // A run that goes on after its first failure (stop_at_failure off) checks
  // collisions only.
  const bool had_failure = result_.failure != FailureKind::None;
  check_collision(p);
  const std::optional<double> wall_clearance = check_obstacles(p, had_failure);
  if (!had_failure) check_constraints(p);
  check_goal(p);
  metrics_.observe(t, p.x.position, people_, active_goal_);

  StepRecord& record = p.record;
  record.t = t;
  record.seq = k;
  record.com = p.x;
  record.omega = omega_;
  record.support = plant_.support();
  record.step_elapsed = plant_.step_elapsed();
  record.people = &people_;
  record.logged_plan_samples = options_.logged_plan_samples;
  record.obstacle_clearance = wall_clearance;
  result_.end_time = t;
  return p;
}

// The deepest contact with a person; the first one is the run's collision.
void WorldRun::check_collision(Period& p) {
  const Person* hit = nullptr;
  Contact deepest;
  for (const auto& person : people_) {
    const Contact c = check_contact(p.x.position, p.x.velocity, robot_.robot_radius, person, robot_.person_radius);
    if (c.colliding && (hit == nullptr || c.clearance < deepest.clearance)) {
      hit = &person;
      deepest = c;
    }
  }
  if (hit == nullptr || result_.collision) return;
  result_.collision = CollisionInfo{hit->id, p.t, deepest};
  report(p, EventRecord::collided(*result_.collision,
                                  "person " + std::to_string(hit->id) + " within D_robot + D_person"));
}

// The measured clearance of the body cylinder to the map (nullopt: no map or
// nothing within obstacle_range); contact is a failure.
std::optional<double> WorldRun::check_obstacles(Period& p, bool had_failure) {
  p.wall_axis_distance = options_.obstacle_range;
  if (!walls_) return std::nullopt;
  std::optional<double> clearance;
  Vec2 nearest = p.x.position;
  p.wall_axis_distance = walls_->distance(p.x.position, &nearest);
  if (p.wall_axis_distance < options_.obstacle_range) {
    clearance = p.wall_axis_distance - robot_.obstacle_radius;
    if (!result_.min_obstacle_clearance || *clearance < *result_.min_obstacle_clearance)
      result_.min_obstacle_clearance = clearance;
  }
  if (!had_failure && clearance && *clearance < -tol_) {
    char detail[kObstacleDetailChars];
    std::snprintf(detail, sizeof detail,
                  "the body cylinder (radius %.3g m) at (%.4f, %.4f) is %.4g m into an obstacle of the "
                  "map (nearest obstacle point (%.4f, %.4f))",
                  robot_.obstacle_radius, p.x.position.x(), p.x.position.y(), -*clearance, nearest.x(),
                  nearest.y());
    report(p, EventRecord::obstacle_contact(p.t, detail, *clearance, nearest));
  }
  return clearance;
}

// (7.11a), (7.11b), and (7.11c) when the feet have just switched.
void WorldRun::check_constraints(Period& p) {
  auto check = [&](FailureKind kind, const ConstraintCheck& c) {
    if (!c.satisfied) report(p, EventRecord::failed(p.t, kind, c.detail, c.margin));
  };
  check(FailureKind::CopOutsideSupport,
        check_cop_in_support(robot_, plant_.support(), centre_of_pressure(p.x, omega_), tol_));
  check(FailureKind::ComOutsideRegion, check_com_in_region(robot_, plant_.support(), p.x.position, tol_));
  if (just_switched_)
    check(FailureKind::StepPlacement,
          check_step_placement(robot_, plant_.previous_support(), plant_.support(), tol_));
}

void WorldRun::check_goal(Period& p) {
  if (active_goal_ != nullptr && active_goal_->mode == planner::GoalMode::Position &&
      result_.goal_reached_time < 0.0 &&
      (p.x.position - active_goal_->position).norm() <= config_.goal.position_tolerance &&
      p.x.velocity.norm() < config_.goal.stop_speed) {
    result_.goal_reached_time = p.t;
    report(p, EventRecord::goal_reached(p.t, p.x.position));
  }
}

bool WorldRun::ends() const {
  const bool stop_now = result_.failure != FailureKind::None && options_.stop_at_failure;
  return stop_now || clock_.reached(scenario_.duration);
}

// ---- exchange with the planner -------------------------------------------------

std::optional<WorldRun::Guidance> WorldRun::exchange(Period& p) {
  const planner::RobotState state = send_crowd_and_state(p);
  const PlanReply reply = driver_.request_plan(state);
  ++result_.states_sent;
  p.record.requested = true;
  p.record.reply = reply.status;
  p.record.plan = reply.plan;
  p.record.sample_index = reply.sample_index;
  p.record.wait_ms = reply.wait_ms;
  p.record.lateness_ms = reply.lateness_ms;
  note_planner(p, reply);

  Guidance g;
  const Verdict verdict = judge(p, state, reply, g);
  if (verdict.failure != FailureKind::None) {
    if (reply.status == PlanReply::Status::Fresh && reply.plan) ++result_.plans_received;
    report(p, EventRecord::failed(p.t, verdict.failure, verdict.detail));
    return std::nullopt;
  }
  count_reply(reply, g);
  take_plan(p, g);
  return g;
}

// The planner lost (the driver's silence timeout) and back: events, counts,
// lateness of the period.
void WorldRun::note_planner(Period& p, const PlanReply& reply) {
  if (reply.lateness_ms > clock_.tau() * 1e3) ++result_.period_overruns;
  result_.max_period_lateness_ms = std::max(result_.max_period_lateness_ms, reply.lateness_ms);
  if (reply.planner_lost && !planner_lost_) {
    planner_lost_ = true;
    ++result_.planner_lost;
    report(p, EventRecord::planner_lost(p.t, reply.message));
  } else if (planner_lost_ && reply.status == PlanReply::Status::Fresh) {
    planner_lost_ = false;
    report(p, EventRecord::planner_back(p.t, "the plan for state " + std::to_string(p.k) + " answers the state"));
  }
}

// The crowd observation (the sensor's: people whose body meets the perception
// circle, with its noise, misses, latency and occlusion), then the state;
// returns the state sent.
planner::RobotState WorldRun::send_crowd_and_state(Period& p) {
  observation_.seq = ++crowd_seq_;
  SensedCrowd sensed = sensor_.observe(p.t, p.x.position, people_);
  observation_.stamp = sensed.stamp;
  observation_.people = std::move(sensed.people);
  p.record.observed = observation_.people.size();
  driver_.send_crowd(observation_);

  planner::RobotState state;
  state.seq = p.k;
  state.stamp = p.t;
  state.com = p.x.position;
  state.com_velocity = p.x.velocity;
  state.com_acceleration = p.x.acceleration;
  state.support = plant_.support();
  state.step_elapsed = plant_.step_elapsed();
  return state;
}

// Which plan to follow at which sample (g), or why none can be.
Verdict WorldRun::judge(Period& p, const planner::RobotState& state, const PlanReply& reply, Guidance& g) {
  g.plan = reply.plan;
  g.sample_index = reply.sample_index;
  g.standing = reply.standing;
  Verdict verdict = validate_reply(reply, state, p.x, options_.state_match_tolerance);
  if (verdict.failure == FailureKind::InvalidPlan && reply.plan != nullptr &&
      reply.plan->status == planner::PlanStatus::SolverFailure && last_plan_.has())
    verdict = follow_previous_plan(p, state, reply, std::move(verdict), g);
  if (verdict.failure == FailureKind::None) verdict = check_planner_map(p, reply, g);
  return verdict;
}

// PLAN_SOLVER_FAILURE means "follow the previous plan" (idl/safewalk.idl): the
// robot follows it as it follows a late plan (LastPlan: its stopping
// continuation, or the plan itself when it ends at rest, then stands).
Verdict WorldRun::follow_previous_plan(Period& p, const planner::RobotState& state, const PlanReply& reply,
                                       Verdict verdict, Guidance& g) const {
  const PlanReply previous = last_plan_.follow(p.t);
  const Verdict fallback = validate_reply(previous, state, p.x, options_.state_match_tolerance);
  if (fallback.failure != FailureKind::None) {
    verdict.detail += "; the previous plan cannot be followed either (" + fallback.detail + ")";
    return verdict;
  }
  g.plan = previous.plan;
  g.sample_index = previous.sample_index;
  g.standing = previous.standing;
  p.record.fallback_reason = "PLAN_SOLVER_FAILURE: " + reply.plan->message;
  return fallback;
}

// A map the planner does not know: its plans see no obstacle where the world
// has one close to the CoM (samples[0]). Checked once, on the first fresh,
// verified plan followed near an obstacle.
Verdict WorldRun::check_planner_map(const Period& p, const PlanReply& reply, const Guidance& g) {
  if (!walls_ || planner_map_checked_ || reply.status != PlanReply::Status::Fresh || g.plan != reply.plan ||
      !verified(reply.plan->status) || !(p.wall_axis_distance < options_.planner_map_check))
    return {};
  planner_map_checked_ = true;
  if (!(reply.plan->obstacle_clearance >= 0.5 * obstacles::kNoObstacleClearance)) return {};
  char detail[kMapDetailChars];
  std::snprintf(detail, sizeof detail,
                "the plan for state %llu reports no obstacle in range (obstacle_clearance 1e9) but the map "
                "'%s' has one %.3f m from the CoM: the planner has no map (start safewalk-server with "
                "--map %s)",
                static_cast<unsigned long long>(p.k), map_->source().c_str(), p.wall_axis_distance,
                map_->source().c_str());
  return {FailureKind::PlannerWithoutMap, detail};
}

void WorldRun::count_reply(const PlanReply& reply, const Guidance& g) {
  if (reply.status == PlanReply::Status::Fresh) {
    ++result_.plans_received;
    const planner::SolveStats& stats = reply.plan->stats;
    result_.solve_ms.push_back(stats.solve_ms);
    result_.solves_max = std::max(result_.solves_max, stats.solves);
    result_.iterations_max = std::max(result_.iterations_max, stats.iterations_max);
    result_.changes_max = std::max(result_.changes_max, stats.active_set_changes_max);
    result_.period_iterations_max = std::max(result_.period_iterations_max, stats.iterations);
    result_.period_changes_max = std::max(result_.period_changes_max, stats.active_set_changes);
    result_.wait_ms.push_back(reply.wait_ms);
    count_sqp(reply.plan->sqp);
  }
  if (reply.status != PlanReply::Status::Fresh || g.plan != reply.plan) ++result_.plans_stale;
  if (reply.status == PlanReply::Status::Fresh && g.plan == reply.plan && g.sample_index == 0)
    last_plan_.keep(*reply.plan);  // a copy: the driver's plan changes
}

// The nonlinear MPC's counters of a fresh plan into the run's figures.
void WorldRun::count_sqp(const planner::SqpStats& sqp) {
  result_.sqp_iterations_max = std::max(result_.sqp_iterations_max, sqp.newton_iterations);
  result_.sqp_first_feasible_max = std::max(result_.sqp_first_feasible_max, sqp.first_feasible_iteration);
  if (sqp.relaxed) ++result_.sqp_relaxed;
  sqp_factorizations_.push_back(static_cast<double>(sqp.factorizations));
}

// The followed plan's jerk, the support's step duration as the plan sees it,
// and the footstep after it.
void WorldRun::take_plan(Period& p, Guidance& g) {
  const planner::Plan& plan = *g.plan;
  p.record.plan = g.plan;
  p.record.sample_index = g.sample_index;
  g.jerk = plan.samples[static_cast<std::size_t>(g.sample_index)].jerk;
  p.record.jerk = g.jerk;
  const int f = find_support(plan, plant_.support());
  if (g.standing) {
    // The plan is over and the robot at rest: it stands on its foot, which
    // lasts another step from now (the planner's hold plan does the same).
    plant_.set_step_duration(plant_.step_elapsed() + config_.mpc.step_duration());
    p.record.support.duration = plant_.support().duration;
  } else if (f >= 0) {
    const auto support = static_cast<std::size_t>(f);
    plant_.set_step_duration(plan.footsteps[support].duration);
    p.record.support.duration = plant_.support().duration;
    if (support + 1 < plan.footsteps.size()) g.next = &plan.footsteps[support + 1];
  }
  if (g.next) p.record.next_footstep = *g.next;
}

// ---- apply ---------------------------------------------------------------------

// An alarm is the rising edge of collision_delay >= 0 (counted from this
// period's sample).
void WorldRun::raise_alarm(Period& p, const Guidance& g) {
  const planner::Plan& plan = *g.plan;
  const int delay = plan.collision_delay >= 0 ? plan.collision_delay - g.sample_index : -1;
  const bool alarm = delay >= 0;
  if (alarm && !alarm_active_) {
    ++result_.alarms;
    if (result_.first_alarm_time < 0.0) result_.first_alarm_time = p.t;
    report(p, EventRecord::alarm(p.t, delay, plan.status));
  }
  alarm_active_ = alarm;
}

void WorldRun::log_period(const Period& p) const {
  if (!log_) return;
  log_->step(p.record);
  for (const auto& e : p.events) log_->event(e);
}

// The period lasts the followed plan's tau: the jerk, the clock, the
// metrics and the people advance by it.
void WorldRun::apply(const Guidance& g) {
  const double tau = g.plan->tau;
  result_.plan_tau_min = std::min(result_.plan_tau_min.value_or(tau), tau);
  result_.plan_tau_max = std::max(result_.plan_tau_max.value_or(tau), tau);
  const RobotDisc robot{plant_.com().position, plant_.com().velocity, robot_.robot_radius};
  just_switched_ = plant_.advance(g.jerk, tau, g.next) == FootEvent::Switched;
  metrics_.apply(g.jerk, tau);
  result_.distance += (plant_.com().position - robot.position).norm();
  crowd_model_->step(people_, robot, tau);  // the people as they were when the robot moved
  clock_.advance(tau);
}

RunResult WorldRun::finish() {
  metrics_.write(result_);
  result_.sqp_factorizations_p50 = median(sqp_factorizations_);
  result_.final_com = plant_.com();
  result_.perception = sensor_.stats();
  result_.final_support = plant_.support();
  result_.capture_point_in_support =
      check_cop_in_support(robot_, plant_.support(), capture_point(plant_.com(), omega_), tol_).satisfied;
  if (com_at_3s_ && result_.end_time > kMeanSpeedFrom + kTimeEpsilon) {
    const double span = result_.end_time - kMeanSpeedFrom;
    result_.mean_speed_after_3s = (plant_.com().position - *com_at_3s_).norm() / span;
    result_.mean_forward_speed_after_3s = (plant_.com().position.x() - com_at_3s_->x()) / span;
  }
  if (log_) log_->summary(scenario_, result_);
  return result_;
}

}  // namespace safewalk::sim
