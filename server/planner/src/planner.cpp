// The planner's control period, as its steps: start the plan, check the
// state, prepare the period's data (initial state, step phase, crowd
// prediction, reference velocities, obstacle halfspaces), stand still when
// there is nothing to do, solve the strategy (settling on the support foot
// first when stopping slowly), check the plan against the map, and publish
// it or fall back to an emergency stop.
#include "safewalk/planner/planner.hpp"

#include "crowd_prediction.hpp"
#include "plan_output.hpp"
#include "previous_plan.hpp"
#include "problem.hpp"
#include "sqp.hpp"
#include "static_obstacles.hpp"
#include "strategies.hpp"
#include "validation.hpp"
#include "warm_start.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>

namespace safewalk::planner {
namespace {
constexpr double kClockEpsilon = 1e-9;     // s: a stamp this much before the previous one went back
constexpr double kMinGoalDistance = 1e-9;  // m: closer to the goal than this, no direction to it
constexpr double kSampleCountTolerance = 1e-6;  // samples: a time left this close to a whole count is one

// What the robot is given in place of the plan it could not have.
const char* fallback_action(Fallback f) {
  switch (f) {
    case Fallback::FollowLastSafe: return "following the last safe plan";
    case Fallback::Hold: return "standing still";
    case Fallback::StoppingPlan: return "a new stopping plan that ignores people";
    case Fallback::None: return "no plan";
  }
  return "no plan";
}
}  // namespace

struct Planner::Impl {
  PlannerConfig cfg;
  std::shared_ptr<const obstacles::ObstacleMap> map;
  int N = 0;
  double T = 0.0;  // step duration, s (mpc.step_duration())

  // Inputs.
  bool has_goal = false;
  WalkGoal goal;
  CrowdObservation crowd;
  bool has_crowd = false;  // an observation was accepted (none: nobody perceived, nothing stale)
  std::string pending_rejection;  // reason of the last rejected goal/crowd
  // The latest goal received and what became of it (every plan reports it).
  std::uint64_t latest_goal_seq = 0;
  GoalFate latest_goal_fate = GoalFate::None;
  std::string latest_goal_message;
  bool goal_reached = false;  // a GOAL_POSITION within goal.position_tolerance this period

  // The period.
  PeriodData data;
  CrowdPrediction crowd_prediction;
  StaticObstacles static_obstacles;
  Strategies strategies;
  PreviousPlan previous;  // last published plan
  Plan plan;
  // The stopping continuation's period (the period's data moved to
  // samples[1]) and plan, reused from period to period.
  PeriodData stop_data;
  Plan stop_plan;

  Impl(const PlannerConfig& c, std::shared_ptr<const obstacles::ObstacleMap> m)
      : cfg(validated(c)), map(std::move(m)), crowd_prediction(cfg), static_obstacles(cfg, map), strategies(cfg) {
    N = cfg.mpc.horizon_samples;
    T = cfg.mpc.step_duration();
    data.velocity_ref.assign(N + 1, Vec2::Zero());
    data.obstacles.assign(N + 1, SampleHalfspace{});
    crowd_prediction.resize(0, data);
  }

  static const PlannerConfig& validated(const PlannerConfig& c) {
    if (auto e = c.validate(); !e.empty()) throw ConfigError(e);
    return c;
  }

  const Plan& run(const RobotState& s) {
    const auto t0 = Clock::now();
    start_plan(plan, s, cfg);
    std::string why_invalid = validate_state(s, cfg);
    if (why_invalid.empty()) why_invalid = timing_disagreement(s);
    if (std::string why = why_invalid; !why.empty()) {
      plan.status = PlanStatus::InvalidInput;
      plan.message = why;
      report_goal(plan);
      plan.stats.solve_ms = elapsed_ms(t0);
      return plan;
    }
    // A robot whose clock went back started a new run: forget the
    // previous plans (warm start, normals, emergency plan), keep goal/crowd.
    if (const Plan* p = previous.get(); p && s.stamp < p->stamp - kClockEpsilon) forget_plans();

    const SolveClock now{s.stamp, s.stamp - s.step_elapsed};
    const bool stopping = prepare_period(s);
    if (std::string why = stale_crowd(s); !why.empty()) return stale_stop(s, now, why, t0);
    if ((!has_goal || stopping) && !data.anyone_in_view() && at_rest(s, cfg.robot)) return stand(s, t0);

    std::string detail;
    SolveOutcome outcome = solve_period(s, now, detail, t0);
    if (outcome == SolveOutcome::SafePlan) {
      std::string why;
      if (!static_obstacles.verify(plan, &why)) {
        outcome = SolveOutcome::ObstacleContact;
        detail = why;
      }
    }
    if (outcome != SolveOutcome::SafePlan) return emergency(s, now, outcome, detail, t0);
    publish(stopping, detail);
    return finish(t0);
  }

  // Fills `data` for the state `s`; returns whether the goal is to stop.
  bool prepare_period(const RobotState& s) {
    data.x0x = AxisState(s.com.x(), s.com_velocity.x(), s.com_acceleration.x());
    data.x0y = AxisState(s.com.y(), s.com_velocity.y(), s.com_acceleration.y());
    data.support = s.support;
    // Phase of the fixed step schedule: the time left on the support foot
    // decides when the next foot lands (a held support lasts longer than T).
    data.step_elapsed = phase_of(s, follow_tau());
    data.follow_tau = follow_tau();
    if (crowd_prediction.predict(crowd, s, previous, data)) strategies.drop_problems();  // sized by the slots
    const bool stopping = set_velocity_reference(s);
    data.stopping = stopping || !has_goal;
    static_obstacles.halfspaces(s, previous, data);
    return stopping;
  }

  // Reference velocity per sample, and whether the robot is stopping.
  bool set_velocity_reference(const RobotState& s) {
    bool stopping = false;
    goal_reached = false;
    for (int i = 0; i <= N; ++i) data.velocity_ref[i].setZero();
    if (!has_goal) return false;
    switch (goal.mode) {
      case GoalMode::Velocity:
        for (int i = 1; i <= N; ++i) data.velocity_ref[i] = goal.velocity;
        break;
      case GoalMode::Stop: stopping = true; break;
      case GoalMode::Position: {
        const double vmax = goal.max_speed > 0 ? goal.max_speed : cfg.goal.default_max_speed;
        if ((goal.position - s.com).norm() < cfg.goal.position_tolerance) {
          stopping = true;
          goal_reached = true;
          break;
        }
        for (int i = 1; i <= N; ++i) {
          const Vec2 c = previous.com_at(s.stamp + i * cfg.mpc.tau, follow_tau(), s.com);
          const Vec2 e = goal.position - c;
          const double dist = e.norm();
          const double speed = std::min(vmax, dist / cfg.goal.approach_time);
          data.velocity_ref[i] = dist > kMinGoalDistance ? Vec2(e / dist * speed) : Vec2::Zero();
        }
        break;
      }
    }
    return stopping;
  }

  // Equivalent elapsed time of a T-long step: T minus the time left on the
  // foot; negative while the robot settles on its foot (the foot lasts longer).
  // `on_tau`: the tau of the plan the state lies on (time_left_on_foot).
  double phase_of(const RobotState& s, double on_tau) const {
    return std::clamp(T - time_left_on_foot(s, on_tau), settle_phase(), T - cfg.mpc.tau);
  }
  // The time left on the support foot, in seconds of mpc.tau: with the
  // nonlinear MPC (variable tau) the count of samples of `on_tau` (the tau
  // of the plan that brought the robot to s: the followed plan's for the
  // period's state, the period's own plan's for its samples[1]) that the
  // robot has left on it, so that the phase is a count of samples
  // (docs/safe_sqp.md).
  double time_left_on_foot(const RobotState& s, double on_tau) const {
    const double left = s.support.duration - s.step_elapsed;
    if (!nonlinear_mpc(cfg)) return left;
    return std::round(left / on_tau) * cfg.mpc.tau;
  }
  // The tau of the period's own plan (samples[1] lies on it).
  double plan_tau() const { return plan.tau > 0.0 ? plan.tau : cfg.mpc.tau; }
  // The tau of the plan the robot follows: the last plan's.
  double follow_tau() const {
    const Plan* p = previous.get();
    return p && p->tau > 0.0 ? p->tau : cfg.mpc.tau;
  }
  // With variable tau, "" when the state's time left on its foot is a whole
  // number of samples of the followed plan's tau (or of mpc.tau: the hold
  // and stopping plans); else why not, naming the field.
  std::string timing_disagreement(const RobotState& s) const {
    if (!nonlinear_mpc(cfg)) return {};
    const double left = s.support.duration - s.step_elapsed;
    for (const double tau : {follow_tau(), cfg.mpc.tau})
      if (std::abs(left / tau - std::round(left / tau)) <= kSampleCountTolerance) return {};
    std::ostringstream m;
    m << "state.support.duration " << s.support.duration << " s with state.step_elapsed " << s.step_elapsed
      << " s leaves " << left << " s on the support foot, not a whole number of samples of the last plan's tau "
      << follow_tau() << " s";
    return m.str();
  }
  // Phase that keeps the support foot beyond the horizon.
  double settle_phase() const { return T - (N + 1) * cfg.mpc.tau; }

  // A robot that is to stop and is slow settles on its support foot: the
  // schedule keeps that foot for the whole horizon (no more steps), so it
  // can come to rest over it instead of swaying from foot to foot. When that
  // is not feasible (the CoM is heading for the other foot), the normal
  // schedule is used.
  SolveOutcome solve_period(const RobotState& s, const SolveClock& now, std::string& detail, Clock::time_point t0) {
    const bool settle = data.stopping && s.com_velocity.norm() < cfg.goal.settle_speed;
    SolveOutcome outcome = SolveOutcome::NoSafePlan;
    for (int attempt = settle ? 0 : 1; attempt < 2 && outcome != SolveOutcome::SafePlan; ++attempt) {
      data.step_elapsed = attempt == 0 ? settle_phase() : phase_of(s, follow_tau());
      detail.clear();
      outcome = strategies.solve(s, data, crowd_prediction.capacity(), now, plan, detail, t0);
    }
    return outcome;
  }

  // Nothing to do and nobody around: a robot at rest stands still.
  const Plan& stand(const RobotState& s, Clock::time_point t0) {
    write_hold_plan(plan, data, s, cfg);
    strategies.forget_last_safe();
    plan.status = !has_goal ? PlanStatus::NoGoal : goal_reached ? PlanStatus::GoalReached : PlanStatus::Stopping;
    plan.message = "standing still";
    std::string why;
    static_obstacles.verify(plan, &why);
    return finish(t0);
  }

  // No safe plan: passive safety (the last safe plan, standing still, a new
  // stop), the collision report of the failed solve kept. A solve stopped at
  // a limit (SolverFailed) falls back the same way, with PLAN_SOLVER_FAILURE
  // and the limit in the message.
  const Plan& emergency(const RobotState& s, const SolveClock& now, SolveOutcome outcome, std::string& detail,
                        Clock::time_point t0) {
    const int delay = plan.collision_delay;
    const double vr = plan.collision_velocity_robot, vp = plan.collision_velocity_person;
    const bool solver_failed = outcome == SolveOutcome::SolverFailed;
    const Fallback fallback = strategies.fall_back(s, data, crowd_prediction.capacity(), now, plan);
    if (fallback == Fallback::None) {
      plan.status = PlanStatus::SolverFailure;
      plan.message = "no safe plan and no previous plan to follow" + (detail.empty() ? "" : ": " + detail) + "; " +
                     strategies.stand_detail();
      return finish(t0);
    }
    if (fallback == Fallback::Hold && !solver_failed)
      detail = detail.empty() ? "standing still" : detail + "; standing still";
    plan.status = solver_failed ? PlanStatus::SolverFailure : PlanStatus::EmergencyStop;
    plan.collision_delay = delay;
    plan.collision_velocity_robot = vr;
    plan.collision_velocity_person = vp;
    // The clearance reported is that of the samples actually sent.
    std::string contact;
    plan.obstacle_clearance = kNoObstacleClearance;
    if (!static_obstacles.verify(plan, &contact)) detail = detail.empty() ? contact : detail + "; " + contact;
    std::ostringstream msg;
    if (solver_failed)
      msg << "solver failure: " << fallback_action(fallback);
    else
      msg << "emergency stop: following the last safe plan";
    if (delay >= 0) msg << "; collision predicted in " << delay << " samples";
    if (!detail.empty()) msg << "; " << detail;
    plan.message = msg.str();
    return finish(t0);
  }

  // "" when the crowd observation in force can be planned against at the
  // state's time; else why not: it is more than crowd.max_age old (or
  // ahead of the state: a clock that went back, another session's crowd).
  std::string stale_crowd(const RobotState& s) const {
    if (!has_crowd) return {};
    const double age = observation_age(crowd, s);
    if (std::abs(age) <= cfg.crowd.max_age) return {};
    std::ostringstream m;
    m << std::fixed << std::setprecision(1) << "crowd stale: observation " << std::abs(age) << " s "
      << (age > 0 ? "old" : "ahead of the state") << ", crowd.max_age " << std::defaultfloat << cfg.crowd.max_age
      << " s";
    return m.str();
  }

  // Passive safety while the crowd is stale (the emergency stop's fallback:
  // the last safe plan, standing still, a stop that ignores people).
  const Plan& stale_stop(const RobotState& s, const SolveClock& now, const std::string& why, Clock::time_point t0) {
    const Fallback fallback = strategies.fall_back(s, data, crowd_prediction.capacity(), now, plan);
    plan.status = fallback == Fallback::None ? PlanStatus::SolverFailure : PlanStatus::EmergencyStop;
    plan.message = why + "; " + fallback_action(fallback);
    if (fallback == Fallback::None) plan.message += ": " + strategies.stand_detail();
    std::string contact;
    plan.obstacle_clearance = kNoObstacleClearance;
    if (fallback != Fallback::None && !static_obstacles.verify(plan, &contact)) plan.message += "; " + contact;
    return finish(t0);
  }

  // A safe plan: kept for emergencies, its status and message.
  void publish(bool stopping, const std::string& detail) {
    strategies.keep_last_safe(plan);
    if (plan.collision_delay >= 0) plan.status = PlanStatus::CollisionMitigation;
    else if (!has_goal) plan.status = PlanStatus::NoGoal;
    else if (stopping) plan.status = goal_reached ? PlanStatus::GoalReached : PlanStatus::Stopping;
    else plan.status = PlanStatus::Walking;
    plan.message = detail;
    if (plan.collision_delay >= 0)
      plan.message = "collision predicted in " + std::to_string(plan.collision_delay) + " samples; mitigating" +
                     (detail.empty() ? "" : "; " + detail);
  }

  // A plan that does not end at rest, or that ends at rest through a
  // predicted collision, gets its stopping continuation from samples[1]
  // (the backup plan of the thesis's section 9.2.1: one trajectory for
  // progress, one for safety), verified like a plan: the robot's
  // constraints (the solve's first level) and the map. Among people it is
  // first the passive-safety stop that keeps clear of the predicted people
  // (continuation_among_people); the stop that ignores them otherwise.
  void add_continuation(Clock::time_point t0) {
    if (!cfg.stopping_continuation || plan.samples.size() < 2) return;
    const bool among_people = data.anyone_in_view();
    if (ends_at_rest(plan, cfg.robot) && !(among_people && plan.collision_delay >= 0)) return;
    const RobotState s1 = state_at_sample(plan, 1);
    stop_data = data;
    stop_data.x0x = AxisState(s1.com.x(), s1.com_velocity.x(), s1.com_acceleration.x());
    stop_data.x0y = AxisState(s1.com.y(), s1.com_velocity.y(), s1.com_acceleration.y());
    stop_data.support = s1.support;
    stop_data.stopping = true;
    // The halfspace of the continuation's sample i is that of the same time.
    for (int i = 1; i <= N; ++i) stop_data.obstacles[i] = data.obstacles[std::min(i + 1, N)];
    start_plan(stop_plan, s1, cfg);
    std::string why;
    bool ok = among_people && continuation_among_people(s1, t0);
    if (!ok) ok = solve_continuation(s1, StopPeople::Ignore, why, t0);
    if (ok && !static_obstacles.verify(stop_plan, &why)) ok = false;
    if (!ok) {
      plan.message += (plan.message.empty() ? "" : "; ") + std::string("no stopping continuation: ") + why;
      return;
    }
    plan.stop_samples = stop_plan.samples;
    plan.stop_footsteps = stop_plan.footsteps;
  }

  // The continuation's solve from s1 into stop_plan; as the period's own
  // stop, a slow robot settles on its foot first.
  bool solve_continuation(const RobotState& s1, StopPeople people, std::string& why, Clock::time_point t0) {
    const bool settle = s1.com_velocity.norm() < cfg.goal.settle_speed;
    for (int attempt = settle ? 0 : 1; attempt < 2; ++attempt) {
      stop_data.step_elapsed = attempt == 0 ? settle_phase() : phase_of(s1, plan_tau());
      if (strategies.continuation(s1, stop_data, crowd_prediction.capacity(), people, plan, stop_plan, why, t0))
        return true;
    }
    return false;
  }

  // The people-aware continuation (passive safety, thesis chapter 4: at
  // rest before any predicted collision): Hierarchy 1 from s1 with the
  // period's people moved one sample on. Continuation sample i is at time
  // t_{i+1}: each person at p + v t_{i+1}, the radius grown by D_v t_{i+1}
  // (7.37) through D_p + D_v tau, the linearization normal of that time.
  // Its hard level holding is the verification; failing it, the caller
  // falls back to the stop that ignores people.
  bool continuation_among_people(const RobotState& s1, Clock::time_point t0) {
    const double tau = cfg.mpc.tau;
    stop_data.position_uncertainty = data.position_uncertainty + data.velocity_uncertainty * tau;
    for (std::size_t k = 0; k < stop_data.people.size(); ++k) {
      PredictedPerson& p = stop_data.people[k];
      if (!p.active) continue;
      p.position = data.people[k].position + tau * data.people[k].velocity;
      for (int i = 1; i <= N; ++i) p.normals[i] = data.people[k].normals[std::min(i + 1, N)];
    }
    std::string why;
    const bool ok = solve_continuation(s1, StopPeople::Respect, why, t0);
    stop_data.position_uncertainty = data.position_uncertainty;
    return ok;
  }

  const Plan& finish(Clock::time_point t0) {
    add_continuation(t0);
    if (!pending_rejection.empty()) {
      plan.message = pending_rejection + (plan.message.empty() ? "" : "; " + plan.message);
      plan.status = PlanStatus::InvalidInput;
      pending_rejection.clear();
    }
    report_goal(plan);
    plan.stats.solve_ms = elapsed_ms(t0);
    previous.keep(plan);
    return plan;
  }

  void report_goal(Plan& p) const {
    p.goal_seq = latest_goal_seq;
    p.goal_fate = latest_goal_fate;
    p.goal_message = latest_goal_message;
  }

  void refuse_goal(std::uint64_t seq, const std::string& why) {
    pending_rejection = "goal rejected (previous goal kept): " + why;
    latest_goal_seq = seq;
    latest_goal_fate = GoalFate::Refused;
    latest_goal_message = why;
  }

  void forget_plans() {
    previous.forget();
    strategies.forget_last_safe();
    crowd_prediction.resize(0, data);  // fresh slots
    strategies.drop_problems();  // and solver memory
  }
};

Planner::Planner(const PlannerConfig& config, std::shared_ptr<const obstacles::ObstacleMap> map)
    : impl_(std::make_unique<Impl>(config, std::move(map))) {}
Planner::~Planner() = default;
Planner::Planner(Planner&&) noexcept = default;
Planner& Planner::operator=(Planner&&) noexcept = default;

std::string Planner::set_goal(const WalkGoal& goal) {
  std::string why = validate_goal(goal, impl_->cfg);
  if (!why.empty()) {
    impl_->refuse_goal(goal.seq, why);
    return why;
  }
  impl_->goal = goal;
  impl_->has_goal = true;
  impl_->latest_goal_seq = goal.seq;
  impl_->latest_goal_fate = GoalFate::Accepted;
  impl_->latest_goal_message.clear();
  return {};
}

void Planner::refuse_goal(std::uint64_t seq, const std::string& why) { impl_->refuse_goal(seq, why); }

std::string Planner::set_crowd(const CrowdObservation& crowd) {
  std::string why = validate_crowd(crowd, impl_->cfg);
  if (!why.empty()) {
    impl_->pending_rejection = "crowd rejected (previous observation kept): " + why;
    return why;
  }
  impl_->crowd = crowd;
  impl_->has_crowd = true;
  return {};
}

const Plan& Planner::plan(const RobotState& state) { return impl_->run(state); }

void Planner::reset() {
  // A fresh planner: same results as a newly constructed one. Assigned in
  // place, so that config() references stay valid across a reset.
  Impl fresh(impl_->cfg, impl_->map);
  *impl_ = std::move(fresh);
}

const PlannerConfig& Planner::config() const { return impl_->cfg; }

}  // namespace safewalk::planner
