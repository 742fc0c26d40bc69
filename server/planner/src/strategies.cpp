#include "strategies.hpp"

#include <limits>
#include <sstream>

namespace safewalk::planner {
namespace {

constexpr double kViolationTolerance = 1e-6;  // m: a hard row counts as met below this
// The stopping continuations' solvers weight the objective of their
// identification phase this many times solver.identification_weight: from
// guesses that violate collision rows, the weighted form's answer then
// needs fewer corrections (16 people, mitigation: -9% of the
// continuations' instructions at 100x, less at 10x and 1000x; docs/planner.md).
constexpr double kContinuationIdentificationScale = 100.0;

// The stop that ignores people repeats with a walk alone, every four steps
// when the walk's feet's yaws alternate (Safe SQP): its periodic guess looks
// two and four steps back and is certified. The people-aware stop is never
// periodic (someone is in view).
PeriodicGuess continuation_periodic_guess(StopPeople people) {
  return people == StopPeople::Ignore ? PeriodicGuess::FourStepsCertified : PeriodicGuess::TwoSteps;
}

// Only an optimum is a plan: a solve stopped at a limit (MaxIterations,
// TimeLimit) or by a breakdown (NumericalError) returns an iterate whose
// levels are not finished, and the planner never publishes it.
bool solved(const solver::Result& r) { return r.info.status == solver::Status::Solved; }

constexpr long kUnbounded = std::numeric_limits<int>::max();  // what is left of no budget

// What is left of a period budget (0 = none) once `spent` is used.
long left_of(int budget, std::uint32_t spent) {
  return budget <= 0 ? kUnbounded : static_cast<long>(budget) - static_cast<long>(spent);
}

// Why a solve did not reach the optimum: the limit reached (the per-solve
// one, or what was left of the period's budget) and its value, or the
// solver's status, with the work done, e.g.
//   "solver stopped at solver.max_iterations = 1 (1 iterations, 0 active-set changes)"
std::string stop_reason(const solver::Result& r, const solver::Settings& settings, const SolveLimits& limits,
                        const PeriodBudget& budget) {
  std::ostringstream m;
  switch (r.info.status) {
    case solver::Status::MaxIterations:
      if (r.info.iterations >= limits.iterations) {
        if (limits.period_iterations)
          m << "solver stopped at the rest of solver.period_max_iterations = " << budget.max_iterations << " ("
            << limits.iterations << " left)";
        else
          m << "solver stopped at solver.max_iterations = " << settings.max_iterations;
      } else if (limits.period_changes) {
        m << "solver stopped at the rest of solver.period_max_active_set_changes = "
          << budget.max_active_set_changes << " (" << limits.changes << " left)";
      } else {
        m << "solver stopped at solver.max_active_set_changes = " << settings.max_active_set_changes;
      }
      break;
    case solver::Status::TimeLimit:
      m << "solver stopped at solver.time_limit = " << settings.time_limit << " s";
      break;
    default:
      m << "solver: " << solver::to_string(r.info.status);
      if (!r.info.message.empty()) m << " (" << r.info.message << ")";
      break;
  }
  m << " (" << r.info.iterations << " iterations, " << r.info.active_set_changes << " active-set changes)";
  return m.str();
}

// SqpStats of a fixed-timing solve: one Newton iteration, its active-set
// changes and their lower bound from the guess (activations_needed).
void fixed_sqp_stats(SqpStats& st, const HierarchySolver& hs, const solver::Result& r) {
  st = SqpStats{};
  st.method = "fixed";
  st.termination = "fixed";
  st.newton_iterations = 1;
  st.first_feasible_iteration = hs.builder().level_violation(r.x, 0) <= kViolationTolerance ? 1 : -1;
  st.relaxed = st.first_feasible_iteration < 0;
  st.factorizations = static_cast<std::uint32_t>(r.info.active_set_changes);
  st.factorization_lower_bound =
      activations_needed(hs.warm_guess() == WarmGuess::Cold ? nullptr : &hs.warm_set(), r.active_set);
  st.qp_ms = r.info.solve_time_s * 1e3;
  st.total_ms = st.qp_ms;
}

// A stop's data: no reference velocity; the people's rows free when it ignores them.
void stop_references(PeriodData& data, StopPeople people) {
  if (people == StopPeople::Ignore)
    for (auto& p : data.people) p.active = false;
  for (auto& v : data.velocity_ref) v.setZero();
}

// "stopping plan: solver solved, feasibility violated by <v> m (<kind> at sample <i>)".
std::string first_level_violated(const ProblemBuilder& b, const solver::Result& r) {
  std::ostringstream m;
  RowTag t;
  const double v = b.level_violation(r.x, 0, &t);
  m << "stopping plan: solver " << solver::to_string(r.info.status) << ", feasibility violated by " << v << " m ("
    << to_string(t.kind) << " at sample " << t.sample << ")";
  return m.str();
}

// The guess of hs's last solve r in the plan's statistics: its wrong rows,
// and whether it was periodic and certified as the answer.
void add_guess_stats(Plan& plan, const HierarchySolver& hs, const solver::Result& r) {
  plan.stats.guess_wrong_rows += static_cast<std::uint32_t>(hs.wrong_rows());
  if (hs.warm_guess() != WarmGuess::Periodic) return;
  ++plan.stats.periodic_guesses;
  if (r.info.level_iterations == 0 && r.info.certified_levels >= static_cast<int>(hs.builder().problem().levels.size()))
    ++plan.stats.periodic_certified;
}

}  // namespace

std::string Strategies::why_stopped(const solver::Result& r) const {
  return stop_reason(r, cfg_.solver, limits_, cfg_.period_budget);
}

bool Strategies::limit_solve(HierarchySolver& hs, const Plan* plan) {
  const solver::Settings& s = cfg_.solver;
  limits_ = SolveLimits{s.max_iterations, s.max_active_set_changes, false, false};
  if (plan != nullptr) {
    const long iterations = left_of(cfg_.period_budget.max_iterations, plan->stats.iterations);
    const long changes = left_of(cfg_.period_budget.max_active_set_changes, plan->stats.active_set_changes);
    if (iterations <= 0 || changes <= 0) return false;
    if (iterations < limits_.iterations) {
      limits_.iterations = static_cast<int>(iterations);
      limits_.period_iterations = true;
    }
    if (changes < limits_.changes) {
      limits_.changes = static_cast<int>(changes);
      limits_.period_changes = true;
    }
  }
  hs.set_work_limits(limits_.iterations, limits_.changes);
  return true;
}

std::string Strategies::budget_spent(const Plan& plan) const {
  const PeriodBudget& b = cfg_.period_budget;
  std::ostringstream m;
  m << "period work budget spent: ";
  if (left_of(b.max_iterations, plan.stats.iterations) <= 0)
    m << "solver.period_max_iterations = " << b.max_iterations;
  else
    m << "solver.period_max_active_set_changes = " << b.max_active_set_changes;
  m << " (" << plan.stats.iterations << " iterations, " << plan.stats.active_set_changes << " active-set changes in "
    << plan.stats.solves << " solves)";
  return m.str();
}

HierarchySolver& Strategies::solver_for(Hierarchy h, int person_slots) {
  auto it = solvers_.find(h);
  if (it == solvers_.end()) {
    // The passive-safety strategies solve Hierarchy 3 only to date the
    // alarm (the maximal collision delay, definition 4). It keeps the
    // thesis's (7.54) there, without the rest state: with it, no plan
    // could escape while stopping, and every infeasible Hierarchy 1 (most
    // of them clear as the person passes) would be reported as a predicted
    // collision (false alarms 21 -> 62 of 100 crowds, first alarms long
    // before the failure: figure 8.1's anticipation no longer saturating
    // at H).
    it = solvers_.emplace(h, std::make_unique<HierarchySolver>(hierarchy_config(h), h, person_slots)).first;
  }
  return *it->second;
}

PlannerConfig Strategies::hierarchy_config(Hierarchy h) const {
  PlannerConfig c = cfg_;
  if (h == Hierarchy::TimeMitigation && hierarchy_of(cfg_.strategy) == Hierarchy::PassiveSafety)
    c.mpc.terminal_rest = false;
  return c;
}

// The nonlinear MPC (docs/safe_sqp.md) when configured, else the
// fixed-timing solve of `hs`; the plan's SqpStats of the solve either way.
const solver::Result& Strategies::solve_main(HierarchySolver& hs, PeriodData& data, int active_horizon,
                                             const SolveClock& now, Plan& plan) {
  const Hierarchy h = hs.builder().hierarchy();
  if (!nonlinear_mpc(cfg_)) {
    const solver::Result& r = hs.solve(data, active_horizon, now);
    fixed_sqp_stats(plan.sqp, hs, r);
    return r;
  }
  const int slots = hs.builder().person_slots();
  auto it = sqp_solvers_.find(h);
  if (it == sqp_solvers_.end() || it->second->problem().person_slots() != slots)
    it = sqp_solvers_.insert_or_assign(h, std::make_unique<SqpSolver>(hierarchy_config(h), h, slots)).first;
  SqpSolver& q = *it->second;
  q.set_work_limits(limits_.iterations, limits_.changes);
  const solver::Result& r = q.solve(data, active_horizon, now, data.follow_tau > 0.0 ? data.follow_tau : cfg_.mpc.tau);
  plan.sqp = q.stats();
  return r;
}

const SqpSolver* Strategies::sqp_of(const HierarchySolver& hs) const {
  if (!nonlinear_mpc(cfg_)) return nullptr;
  return sqp_solvers_.at(hs.builder().hierarchy()).get();
}

const ProblemBuilder& Strategies::main_builder(const HierarchySolver& hs) const {
  const SqpSolver* q = sqp_of(hs);
  return q ? q->builder() : hs.builder();
}

void Strategies::remember_main(HierarchySolver& hs, const solver::Result& r, const SolveClock& now) {
  if (nonlinear_mpc(cfg_)) sqp_solvers_.at(hs.builder().hierarchy())->remember(now);
  else hs.remember(r, now);
}

bool Strategies::main_holds(const HierarchySolver& hs, const Eigen::VectorXd& x) const {
  const SqpSolver* q = sqp_of(hs);
  return q ? q->feasible() : hs.builder().level_violation(x, 0) <= kViolationTolerance;
}

void Strategies::write_main_plan(const HierarchySolver& hs, Plan& plan, const PeriodData& data,
                                 const Eigen::VectorXd& x, const RobotState& s, int horizon) {
  if (const SqpSolver* q = sqp_of(hs)) q->write_plan(plan, data, s, horizon);
  else write_plan(plan, hs.builder(), data, physical(hs.builder(), x), s, horizon, cfg_);
}

void Strategies::write_main_collision_report(const HierarchySolver& hs, Plan& plan, const PeriodData& data,
                                             const Eigen::VectorXd& x, int horizon) {
  if (const SqpSolver* q = sqp_of(hs))
    write_collision_report(plan, q->builder(), q->fixed_data(), physical(q->builder(), x), horizon, q->tau());
  else
    write_collision_report(plan, hs.builder(), data, physical(hs.builder(), x), horizon, cfg_.mpc.tau);
}

const Eigen::VectorXd& Strategies::physical(const ProblemBuilder& b, const Eigen::VectorXd& x) {
  b.physical(x, x_physical_);
  return x_physical_;
}

SolveOutcome Strategies::solve(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now,
                               Plan& plan, std::string& detail, Clock::time_point t0) {
  plan.sqp = SqpStats{};
  Hierarchy h = hierarchy_of(cfg_.strategy);
  // Nobody in view: Hierarchy 3's N collision levels are empty, and the
  // two-level problem {F, O} > objectives has exactly the same solution.
  if (h == Hierarchy::TimeMitigation && !data.anyone_in_view()) h = Hierarchy::Plain;
  if (h == Hierarchy::PassiveSafety) return solve_passive_safety(s, data, person_slots, now, plan, detail, t0);
  return solve_hierarchy(h, s, data, person_slots, now, plan, detail, t0);
}

// Hierarchy 1 over N samples, and for the deferrable stop over N-1 .. N_min
// samples until its hard level holds (4.27). None holds: the alarm, dated
// by the hierarchy of time.
SolveOutcome Strategies::solve_passive_safety(const RobotState& s, PeriodData& data, int person_slots,
                                              const SolveClock& now, Plan& plan, std::string& detail,
                                              Clock::time_point t0) {
  const int N = cfg_.mpc.horizon_samples;
  HierarchySolver& hs = solver_for(Hierarchy::PassiveSafety, person_slots);
  const int n_min = cfg_.strategy == Strategy::DeferrableStop ? cfg_.mpc.min_horizon_samples : N;
  std::string stopped;  // the first horizon whose solve stopped short of the optimum
  for (int Na = N; Na >= n_min; --Na) {
    // The period's budget spent: no shorter horizon is tried, the last
    // safe plan is followed (as when no horizon is safe).
    if (!limit_solve(hs, &plan)) {
      if (stopped.empty()) stopped = "horizon " + std::to_string(Na) + ": " + budget_spent(plan);
      break;
    }
    const solver::Result& r = solve_main(hs, data, Na, now, plan);
    add_solve_stats(plan, r, t0);
    if (!nonlinear_mpc(cfg_)) add_guess_stats(plan, hs, r);
    if (!solved(r)) {
      // Not a safe plan; a shorter horizon may still give one.
      if (stopped.empty()) stopped = "horizon " + std::to_string(Na) + ": " + why_stopped(r);
      continue;
    }
    if (main_holds(hs, r.x)) {
      remember_main(hs, r, now);
      plan_source_ = sqp_of(hs) ? nullptr : &hs;
      write_main_plan(hs, plan, data, r.x, s, Na);
      if (Na < N) detail = "horizon shortened to " + std::to_string(Na) + " samples (deferrable stop)";
      if (!stopped.empty()) detail += "; " + stopped;
      return SolveOutcome::SafePlan;
    }
    // The next, shorter horizon starts from this one's answer (the rows of
    // its samples are the same, one sample's terminal rows move): the
    // worst periods' active-set changes halve (docs/performance.md). The
    // last horizon's answer is not remembered: the next period starts from
    // the one before it, or from the last safe plan's solve.
    if (Na > n_min) remember_main(hs, r, now);
  }
  // The alarm: how far ahead the collision is, from the hierarchy of time.
  // A diagnosis stopped short of its optimum dates nothing: no report.
  HierarchySolver& diag = solver_for(Hierarchy::TimeMitigation, person_slots);
  std::string diagnosis;
  if (!limit_solve(diag, &plan)) {
    diagnosis = "collision diagnosis: not solved (period work budget spent)";
    detail = stopped.empty() ? diagnosis : stopped + "; " + diagnosis;
    return SolveOutcome::SolverFailed;
  }
  const SqpStats main_sqp = plan.sqp;  // the counters stay those of the main problem
  const solver::Result& r = solve_main(diag, data, N, now, plan);
  plan.sqp = main_sqp;
  add_solve_stats(plan, r, t0);
  if (!nonlinear_mpc(cfg_)) add_guess_stats(plan, diag, r);
  if (solved(r)) {
    remember_main(diag, r, now);
    write_main_collision_report(diag, plan, data, r.x, N);
  } else {
    diagnosis = "collision diagnosis: " + why_stopped(r);
  }
  // Every horizon solved and none safe: the emergency of passive safety.
  // A horizon stopped at a limit may have had a safe plan: a solver failure.
  detail = stopped.empty() ? diagnosis : diagnosis.empty() ? stopped : stopped + "; " + diagnosis;
  return stopped.empty() ? SolveOutcome::NoSafePlan : SolveOutcome::SolverFailed;
}

// Hierarchies 3 (or its two-level reduction), 4 and 5 over N samples.
SolveOutcome Strategies::solve_hierarchy(Hierarchy h, const RobotState& s, PeriodData& data, int person_slots,
                                         const SolveClock& now, Plan& plan, std::string& detail,
                                         Clock::time_point t0) {
  const int N = cfg_.mpc.horizon_samples;
  HierarchySolver& hs = solver_for(h, person_slots);
  if (!limit_solve(hs, &plan)) {
    detail = budget_spent(plan);
    return SolveOutcome::SolverFailed;
  }
  const solver::Result& r = solve_main(hs, data, N, now, plan);
  add_solve_stats(plan, r, t0);
  if (!nonlinear_mpc(cfg_)) add_guess_stats(plan, hs, r);
  if (!solved(r)) {
    detail = why_stopped(r);
    return SolveOutcome::SolverFailed;
  }
  const ProblemBuilder& b = main_builder(hs);
  // Hierarchy 3: feasibility + obstacles + stop. Hierarchies 4 and 5 relax
  // feasibility by design; what they must never relax is the obstacle rows.
  const bool checked = h == Hierarchy::TimeMitigation || h == Hierarchy::Plain;
  if (checked && !main_holds(hs, r.x)) return SolveOutcome::NoSafePlan;
  remember_main(hs, r, now);
  plan_source_ = sqp_of(hs) ? nullptr : &hs;
  write_main_plan(hs, plan, data, r.x, s, N);
  write_main_collision_report(hs, plan, data, r.x, N);
  if (h == Hierarchy::Relaxed || h == Hierarchy::CollisionFirst) {
    // These hierarchies trade the robot's feasibility for collisions: say
    // so when the plan does (it may not be walkable: a fall).
    RowTag t;
    const double v = b.feasibility_violation(r.x, &t);
    if (v > kViolationTolerance) {
      std::ostringstream m;
      m << "feasibility relaxed: " << to_string(t.kind) << " at sample " << t.sample << " violated by " << v
        << " (the plan may not be walkable)";
      detail = m.str();
    }
  }
  return SolveOutcome::SafePlan;
}

Fallback Strategies::fall_back(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now,
                               Plan& plan) {
  if (has_last_safe_ && follow_plan(plan, last_safe_, s, last_safe_.tau)) {
    plan.tau = last_safe_.tau;  // its samples' period (the nonlinear MPC's tau)
    return Fallback::FollowLastSafe;
  }
  plan_source_ = nullptr;
  if (at_rest(s, cfg_.robot)) {
    // Passive safety at its end: stand still until walking is safe again.
    write_hold_plan(plan, data, s, cfg_);
    has_last_safe_ = false;
    return Fallback::Hold;
  }
  return stand_still(s, data, person_slots, now, plan) ? Fallback::StoppingPlan : Fallback::None;
}

// The last safe plan ran out: plan a stop ignoring people (passive safety:
// the robot stands), still within every robot constraint.
bool Strategies::stand_still(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now,
                             Plan& plan) {
  const solver::Result* r = nullptr;
  HierarchySolver& hs = solver_for(Hierarchy::PassiveSafety, person_slots);
  limit_solve(hs, nullptr);  // the per-solve limits only: the last resort of the period
  if (!solve_stop(hs, s, data, now, plan, stand_detail_, &r)) return false;
  keep_last_safe(plan);
  return true;
}

bool Strategies::continuation(const RobotState& s1, PeriodData& data, int person_slots, StopPeople people,
                              Plan& plan, Plan& stop, std::string& why, Clock::time_point t0) {
  std::unique_ptr<HierarchySolver>& hs = continuation_solvers_[static_cast<std::size_t>(people)];
  if (!hs || hs->builder().person_slots() != person_slots)
    hs = std::make_unique<HierarchySolver>(cfg_, Hierarchy::PassiveSafety, person_slots, ShiftedGuess::Completed,
                                           kContinuationIdentificationScale, continuation_periodic_guess(people));
  const SolveClock now{s1.stamp, s1.stamp - s1.step_elapsed};
  if (!limit_solve(*hs, &plan)) {
    why = budget_spent(plan);
    return false;
  }
  const solver::Result* r = nullptr;
  bool prepared = false;
  if (people == StopPeople::Respect && plan.collision_delay >= 0) {
    // A plan that predicts a collision seldom has a people-aware stop from
    // its samples[1] (16 of 360 in the oncoming crowd under mitigation):
    // the first level alone decides whether it holds, for less work than
    // the whole solve when it does not (docs/planner.md).
    // With the nonlinear MPC the plan is no fixed-timing solve to borrow:
    // the guess is this stop's own previous solve, a stop whose first level
    // held, and its active set is a poor start for a first level that does
    // not (16 people at table 8.9's boxes: -7.7% of the continuations'
    // instructions from its point alone; decisions.md, "Planner").
    stop_references(data, people);
    const FirstLevelGuess first = nonlinear_mpc(cfg_) ? FirstLevelGuess::PointOnly : FirstLevelGuess::SetAndPoint;
    const solver::Result& c = hs->solve_first_level_from(plan_source_ != nullptr ? *plan_source_ : *hs, data,
                                                         cfg_.mpc.horizon_samples, now, first);
    add_solve_stats(plan, c, t0);
    if (solved(c) && hs->builder().level_violation(c.x, 0) > kViolationTolerance) {
      why = first_level_violated(hs->builder(), c);
      return false;
    }
    if (!limit_solve(*hs, &plan)) {
      why = budget_spent(plan);
      return false;
    }
    prepared = true;
  }
  // The people-aware stop starts from the plan's own solve shifted by one
  // sample: the continuation's sample i is the plan's sample i + 1, from
  // the same state samples[1], with the same people at the same times;
  // its previous solve started from another state (the previous plan's
  // samples[1]) and is a worse guess. The stop that ignores people starts
  // from its own previous solve (the plan's solve has the people's rows).
  // With nobody in view the plain hierarchy's plan (mitigation walking
  // alone: {F, O} > objectives) is a candidate for the stop that ignores
  // people too, beside its own memory (the one of the two whose x violates
  // the first level less): fixed timing walking alone, -8% of the
  // continuation's instructions. Not from Hierarchy 1's plan (the
  // emergency stop's walk: +33%; decisions.md, "Planner").
  const bool plain_plan = plan_source_ != nullptr && plan_source_->builder().hierarchy() == Hierarchy::Plain;
  const HierarchySolver* guess =
      people == StopPeople::Respect || (plain_plan && !data.anyone_in_view()) ? plan_source_ : nullptr;
  const bool ok = solve_stop(*hs, s1, data, now, stop, why, &r, people, guess, prepared);
  if (r != nullptr) {
    add_solve_stats(plan, *r, t0);
    add_guess_stats(plan, *hs, *r);
  }
  if (r != nullptr && solved(*r)) hs->remember(*r, now);
  return ok;
}

bool Strategies::solve_stop(HierarchySolver& hs, const RobotState& s, PeriodData& data, const SolveClock& now,
                            Plan& plan, std::string& why, const solver::Result** result, StopPeople people,
                            const HierarchySolver* guess, bool prepared) {
  const int N = cfg_.mpc.horizon_samples;
  stop_references(data, people);
  const solver::Result& r = prepared ? hs.solve_prepared() : hs.solve_from(guess != nullptr ? *guess : hs, data, N, now);
  *result = &r;
  if (!solved(r)) {
    why = "stopping plan: " + why_stopped(r);
    return false;
  }
  if (hs.builder().level_violation(r.x, 0) > kViolationTolerance) {
    why = first_level_violated(hs.builder(), r);
    return false;
  }
  write_plan(plan, hs.builder(), data, physical(hs.builder(), r.x), s, N, cfg_);
  return true;
}

}  // namespace safewalk::planner
