// The safe navigation strategies of chapter 4: solving the strategy's
// hierarchy for a period (with the deferrable stop's shorter horizons and
// the passive-safety alarm), and the fallbacks of an emergency (the last
// safe plan, standing still, a new stopping plan).
#pragma once

#include "plan_output.hpp"
#include "problem.hpp"
#include "sqp.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"
#include "warm_start.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

namespace safewalk::planner {

/// What solving the strategy's hierarchy gave.
enum class SolveOutcome : std::uint8_t {
  SafePlan,      ///< a plan is written whose hard rows hold: it can be followed
  NoSafePlan,    ///< the hard level cannot hold (a collision or a fall ahead): emergency
  SolverFailed,  ///< a solve stopped at a limit (solver.max_iterations, max_active_set_changes,
                 ///< time_limit) or broke down: its iterate is no plan; emergency, PLAN_SOLVER_FAILURE
  ObstacleContact,  ///< (the planner's check after a SafePlan) the plan touches a static obstacle: emergency
};

/// What an emergency falls back to.
enum class Fallback : std::uint8_t {
  FollowLastSafe,  ///< the rest of the last safe plan (passive safety)
  Hold,            ///< at rest with no plan left: stand still on the support foot
  StoppingPlan,    ///< a new stopping plan that ignores people, within the robot's constraints
  None,            ///< no plan at all (solver failure)
};

/// Whether a stopping plan keeps the predicted people's collision rows.
enum class StopPeople : std::uint8_t { Ignore, Respect };
inline constexpr std::size_t kNumStopPeople = 2;  // the values of StopPeople

/// The work limits of a solve: the per-solve ones (solver.max_iterations,
/// max_active_set_changes), or what is left of the period's budget when
/// that is less (period_*: the limit is the budget's rest).
struct SolveLimits {
  int iterations = 0;
  int changes = 0;
  bool period_iterations = false;
  bool period_changes = false;
};

class Strategies {
 public:
  explicit Strategies(const PlannerConfig& config) : cfg_(config) {}

  /// Drops the hierarchies' problems and solvers (their sizes follow the
  /// number of person slots; they are rebuilt on their next use).
  void drop_problems() {
    solvers_.clear();
    sqp_solvers_.clear();
    for (auto& c : continuation_solvers_) c.reset();
    plan_source_ = nullptr;
  }

  /// Solves the configured strategy for the period `data` (person_slots
  /// slots) of the state `s`. Only a solve that reached its optimum can
  /// give a plan. On SafePlan the plan's samples, footsteps and collision
  /// report are written; on NoSafePlan (and on the passive-safety
  /// strategies' SolverFailed) the collision report of the hierarchy of
  /// time may be. Statistics are added in every case; `detail` says what is
  /// worth saying (a shortened horizon, relaxed feasibility, the limit a
  /// solve stopped at and its value).
  SolveOutcome solve(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now, Plan& plan,
                     std::string& detail, Clock::time_point t0);

  /// Emergency: the rest of the last safe plan; at rest, the hold plan; else
  /// a stop that ignores people (data's people and references are cleared
  /// for it). Writes the plan's samples and footsteps (not on None; then
  /// stand_detail() says why the stop failed).
  Fallback fall_back(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now, Plan& plan);
  const std::string& stand_detail() const { return stand_detail_; }

  /// The stopping continuation from the state `s1` (a plan's samples[1]),
  /// solved by a solver of its own (the strategy's warm starts stay as they
  /// were). `data` is the period's data moved to s1. With
  /// Each kind of stop has a Hierarchy-1 solver of its own, so that each
  /// is warm-started from its own previous solve (a converged solve is
  /// remembered even when its hard level fails: it is the next period's
  /// guess of the same problem). With
  /// StopPeople::Respect, the passive-safety stop of Hierarchy 1 (the
  /// emergency-stop strategy's: rest at N with every collision row of
  /// data's people met in its hard level); with StopPeople::Ignore, a stop
  /// that ignores people, as the emergency's stopping plan (data's people
  /// are cleared for it). On success writes `stop` (samples and footsteps
  /// from s1) and adds the solve to `plan`'s statistics; otherwise `why`
  /// says why there is none.
  bool continuation(const RobotState& s1, PeriodData& data, int person_slots, StopPeople people, Plan& plan,
                    Plan& stop, std::string& why, Clock::time_point t0);

  /// The last safe plan, followed in an emergency.
  void keep_last_safe(const Plan& plan) {
    last_safe_ = plan;
    has_last_safe_ = true;
  }
  void forget_last_safe() { has_last_safe_ = false; }

 private:
  HierarchySolver& solver_for(Hierarchy h, int person_slots);
  // The configuration of hierarchy h's problem (the passive-safety
  // strategies' diagnosis of Hierarchy 3 has no rest state).
  PlannerConfig hierarchy_config(Hierarchy h) const;
  // The solve of the period's problem of hs's hierarchy: the nonlinear MPC
  // (sqp.hpp) when configured, else hs's own; its builder (the fixed-timing
  // rows of the answer's tau) and its memory for the next period.
  const solver::Result& solve_main(HierarchySolver& hs, PeriodData& data, int active_horizon,
                                   const SolveClock& now, Plan& plan);
  const ProblemBuilder& main_builder(const HierarchySolver& hs) const;
  void remember_main(HierarchySolver& hs, const solver::Result& r, const SolveClock& now);
  // The nonlinear MPC's solver of hs's hierarchy (nullptr: fixed timing).
  const SqpSolver* sqp_of(const HierarchySolver& hs) const;
  // The answer x of hs's hierarchy can be followed: its hard level holds
  // (the nonlinear MPC: its nonlinear constraints hold).
  bool main_holds(const HierarchySolver& hs, const Eigen::VectorXd& x) const;
  void write_main_plan(const HierarchySolver& hs, Plan& plan, const PeriodData& data, const Eigen::VectorXd& x,
                       const RobotState& s, int horizon);
  void write_main_collision_report(const HierarchySolver& hs, Plan& plan, const PeriodData& data,
                                   const Eigen::VectorXd& x, int horizon);
  SolveOutcome solve_passive_safety(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now,
                                    Plan& plan, std::string& detail, Clock::time_point t0);
  SolveOutcome solve_hierarchy(Hierarchy h, const RobotState& s, PeriodData& data, int person_slots,
                               const SolveClock& now, Plan& plan, std::string& detail, Clock::time_point t0);
  bool stand_still(const RobotState& s, PeriodData& data, int person_slots, const SolveClock& now, Plan& plan);
  // A stop from `s` ignoring people (or respecting them), solved by `hs`
  // into `plan`; false with the reason in `why` when the solve or the hard
  // level (the robot's constraints, and the people's rows if kept) fails.
  bool solve_stop(HierarchySolver& hs, const RobotState& s, PeriodData& data, const SolveClock& now, Plan& plan,
                  std::string& why, const solver::Result** result, StopPeople people = StopPeople::Ignore,
                  const HierarchySolver* guess = nullptr, bool prepared = false);
  // The period's work budget (PlannerConfig::period_budget): sets hs's
  // limits for its next solve to the per-solve ones, or to what is left of
  // the budget after the solves `plan` counts when that is less (plan
  // nullptr: the per-solve ones). False when the budget is spent: no solve.
  bool limit_solve(HierarchySolver& hs, const Plan* plan);
  // "period work budget spent: solver.period_max_iterations = ... (...)".
  std::string budget_spent(const Plan& plan) const;
  // Why the last solve (limited by limits_) did not reach its optimum.
  std::string why_stopped(const solver::Result& r) const;
  // The solution of b in physical units, in a reused buffer.
  const Eigen::VectorXd& physical(const ProblemBuilder& b, const Eigen::VectorXd& x);

  PlannerConfig cfg_;
  std::map<Hierarchy, std::unique_ptr<HierarchySolver>> solvers_;
  std::map<Hierarchy, std::unique_ptr<SqpSolver>> sqp_solvers_;  // the nonlinear MPC's, when configured
  // Hierarchy 1, for the stopping continuations, one per StopPeople.
  std::array<std::unique_ptr<HierarchySolver>, kNumStopPeople> continuation_solvers_;
  // The solver whose memory is the solve of the period's plan (the new
  // plan's, or the last safe plan's that an emergency follows); nullptr
  // when the plan is no remembered solve (a hold, a new stopping plan).
  const HierarchySolver* plan_source_ = nullptr;
  Eigen::VectorXd x_physical_;
  Plan last_safe_;  // last plan whose hard level held
  bool has_last_safe_ = false;
  std::string stand_detail_;
  SolveLimits limits_;  // of the last solve
};

}  // namespace safewalk::planner
