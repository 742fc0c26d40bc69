#include "strategies.hpp"

#include <sstream>

namespace safewalk::planner {
namespace {

constexpr double kViolationTolerance = 1e-6;  // m: a hard row counts as met below this

bool usable(const solver::Result& r) {
  return r.info.status == solver::Status::Solved || r.info.status == solver::Status::MaxIterations ||
         r.info.status == solver::Status::TimeLimit;
}

}  // namespace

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
    PlannerConfig c = cfg_;
    if (h == Hierarchy::TimeMitigation && hierarchy_of(cfg_.strategy) == Hierarchy::PassiveSafety)
      c.mpc.terminal_rest = false;
    it = solvers_.emplace(h, std::make_unique<HierarchySolver>(c, h, person_slots)).first;
  }
  return *it->second;
}

const Eigen::VectorXd& Strategies::physical(const ProblemBuilder& b, const Eigen::VectorXd& x) {
  b.physical(x, x_physical_);
  return x_physical_;
}

SolveOutcome Strategies::solve(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now,
                               Plan& plan, std::string& detail, Clock::time_point t0) {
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
  for (int Na = N; Na >= n_min; --Na) {
    const solver::Result& r = hs.solve(data, Na, now);
    add_solve_stats(plan, r, t0);
    if (!usable(r)) continue;
    if (hs.builder().level_violation(r.x, 0) <= kViolationTolerance) {
      hs.remember(r, now);
      write_plan(plan, hs.builder(), data, physical(hs.builder(), r.x), s, Na, cfg_);
      if (Na < N) detail = "horizon shortened to " + std::to_string(Na) + " samples (deferrable stop)";
      return SolveOutcome::SafePlan;
    }
  }
  // The alarm: how far ahead the collision is, from the hierarchy of time.
  HierarchySolver& diag = solver_for(Hierarchy::TimeMitigation, person_slots);
  const solver::Result& r = diag.solve(data, N, now);
  add_solve_stats(plan, r, t0);
  if (usable(r)) {
    diag.remember(r, now);
    write_collision_report(plan, diag.builder(), data, physical(diag.builder(), r.x), N, cfg_.mpc.tau);
  }
  return SolveOutcome::NoSafePlan;
}

// Hierarchies 3 (or its two-level reduction), 4 and 5 over N samples.
SolveOutcome Strategies::solve_hierarchy(Hierarchy h, const RobotState& s, PeriodData& data, int person_slots,
                                         const SolveClock& now, Plan& plan, std::string& detail,
                                         Clock::time_point t0) {
  const int N = cfg_.mpc.horizon_samples;
  HierarchySolver& hs = solver_for(h, person_slots);
  const solver::Result& r = hs.solve(data, N, now);
  add_solve_stats(plan, r, t0);
  if (!usable(r)) {
    detail = std::string("solver: ") + solver::to_string(r.info.status);
    return SolveOutcome::SolverFailed;
  }
  const ProblemBuilder& b = hs.builder();
  if (!hard_level_holds(b, r.x)) return SolveOutcome::NoSafePlan;
  hs.remember(r, now);
  write_plan(plan, b, data, physical(b, r.x), s, N, cfg_);
  write_collision_report(plan, b, data, physical(b, r.x), N, cfg_.mpc.tau);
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

bool Strategies::hard_level_holds(const ProblemBuilder& b, const Eigen::VectorXd& x) const {
  // Hierarchy 3: feasibility + obstacles + stop. Hierarchies 4 and 5 relax
  // feasibility by design; what they must never relax is the obstacle rows.
  if (b.hierarchy() == Hierarchy::TimeMitigation || b.hierarchy() == Hierarchy::Plain)
    return b.level_violation(x, 0) <= kViolationTolerance;
  return true;
}

Fallback Strategies::fall_back(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now,
                               Plan& plan) {
  if (has_last_safe_ && follow_plan(plan, last_safe_, s, cfg_.mpc.tau)) return Fallback::FollowLastSafe;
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
  const int N = cfg_.mpc.horizon_samples;
  for (auto& p : data.people) p.active = false;
  for (auto& v : data.velocity_ref) v.setZero();
  HierarchySolver& hs = solver_for(Hierarchy::PassiveSafety, person_slots);
  const solver::Result& r = hs.solve(data, N, now);
  if (!usable(r) || hs.builder().level_violation(r.x, 0) > kViolationTolerance) {
    std::ostringstream m;
    RowTag t;
    const double v = hs.builder().level_violation(r.x, 0, &t);
    m << "stopping plan: solver " << solver::to_string(r.info.status) << ", feasibility violated by " << v << " m ("
      << to_string(t.kind) << " at sample " << t.sample << ")";
    stand_detail_ = m.str();
    return false;
  }
  write_plan(plan, hs.builder(), data, physical(hs.builder(), r.x), s, N, cfg_);
  keep_last_safe(plan);
  return true;
}

}  // namespace safewalk::planner
