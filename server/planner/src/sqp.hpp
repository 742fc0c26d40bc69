// safewalk::planner — the nonlinear MPC (7.57) of one hierarchy solved by
// Safe SQP (Algorithm 3 of N. Bohórquez Dorante, "Design of safe control
// laws for the locomotion of biped robots", PhD thesis, Université Grenoble
// Alpes, 2018; docs/safe_sqp.md): its QP at an iterate (sqp_problem.hpp),
// the trust-region box on (tau, theta), the iterations, the counters of
// SqpStats; or by the line-search SQP baseline (Algorithm 2,
// line_search_sqp.cpp) with sqp.method line_search. The answer is also given in the fixed-timing variables of
// ProblemBuilder at the answer's tau, with a ProblemBuilder of that tau, so
// that the strategies' reports and the plan output read it as a
// fixed-timing solution of that tau.
#pragma once

#include "line_search_sqp.hpp"
#include "problem.hpp"
#include "sqp_problem.hpp"
#include "warm_start.hpp"

#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"
#include "safewalk/solver/lexls.hpp"

#include <memory>
#include <vector>

namespace safewalk::planner {

/// Whether the planner solves the nonlinear MPC (a non-zero interval, or
/// sqp.always) rather than the fixed-timing problem.
bool nonlinear_mpc(const PlannerConfig& config);

/// The rows and simple bounds held at a bound (lb or ub; equalities are
/// held from the start) in `answer` and not so in `guess` (nullptr: a cold
/// start): each is at least one activation, so their count is a lower bound
/// of the active-set changes of the solves from `guess` to `answer`
/// (SqpStats::factorization_lower_bound).
std::uint32_t activations_needed(const solver::ActiveSet* guess, const solver::ActiveSet& answer);

/// The thesis's lower bound of factorizations (section 8.3.3: the fewest
/// additions and removals of the working set from the guess to the optimal
/// active set): the rows and simple bounds held at a bound in `answer` and
/// not so in `guess` (activations) plus those held in `guess` and not so in
/// `answer` (deactivations; a row held at the other bound counts twice).
/// Equalities are held in both. The Safe SQP period's
/// SqpStats::factorization_lower_bound.
std::uint32_t active_set_distance(const solver::ActiveSet* guess, const solver::ActiveSet& answer);

class SqpSolver {
 public:
  SqpSolver(const PlannerConfig& config, Hierarchy hierarchy, int person_slots);

  /// Solves the problem of `data` with `active_horizon` constrained samples
  /// (stored in data.active_horizon; data.step_elapsed counts samples of
  /// mpc.tau, as the fixed-timing schedule). The box is centred on
  /// `centre_tau` (the tau the robot follows) and on the yaws remembered of
  /// the last accepted answer. The returned result's x is in the variables
  /// of builder() (scaled as ProblemBuilder's), its info the sum of the QPs'
  /// work and the last QP's status.
  const solver::Result& solve(PeriodData& data, int active_horizon, const SolveClock& now, double centre_tau);

  /// The answer meets the nonlinear constraints (its hard rows hold, or
  /// their nonlinear violation (6.44) is within sqp.tolerance).
  bool feasible() const { return feasible_; }
  /// The fixed-timing problem at the last answer's tau, built for its data.
  const ProblemBuilder& builder() const { return *fixed_; }
  /// The period's data as builder() reads it (the phase in samples of tau()).
  const PeriodData& fixed_data() const { return fixed_data_; }
  const SqpProblem& problem() const { return problem_; }
  const SqpStats& stats() const { return stats_; }
  /// The last answer (z of SqpProblem) and its tau.
  const Eigen::VectorXd& answer() const { return z_; }
  double tau() const { return z_(problem_.tau_var()); }

  /// Writes the plan of the last answer (samples 0..horizon at its tau,
  /// footsteps with its yaws and durations N_s tau).
  void write_plan(Plan& plan, const PeriodData& data, const RobotState& s, int horizon) const;
  /// The next problems' box is centred on this answer's yaws.
  void remember(const SolveClock& now);

  void set_work_limits(int max_iterations, int max_active_set_changes) {
    solver_.set_work_limits(max_iterations, max_active_set_changes);
  }

 private:
  void centre(const PeriodData& data, const SolveClock& now, double centre_tau);
  void box_at(const PeriodData& data, double scale, SqpBox& box) const;
  void shifted_guess(const PeriodData& data);
  const ProblemBuilder& builder_for(double tau, const PeriodData& data);
  void answer_to_fixed(const PeriodData& data);
  // Solves the QP of Newton iteration k (warm-started from the last QP, the
  // first from the last period's or, with two_steps, two steps back) and
  // adds its work to stats_ and result_; point_only: the first QP from the
  // guess's point alone.
  const solver::Result& solve_qp(const solver::Problem& qp, int k, const PeriodData& data, bool point_only = false);
  // z (an answer in box_) on a side of the box that is not tau_min, tau_max.
  bool on_box_side(const Eigen::VectorXd& z) const;
  // Algorithm 2 from z_k_ (line_search_sqp.cpp).
  void solve_line_search(PeriodData& data);
  // Appends an iteration to sqp.trace when set.
  void record(const SqpIterate& it) const {
    if (config_.sqp.trace) config_.sqp.trace->iterates.push_back(it);
  }

  PlannerConfig config_;
  Hierarchy hierarchy_;
  int person_slots_ = 0;
  SqpProblem problem_;
  solver::LexLsSolver solver_;
  std::unique_ptr<ProblemBuilder> fixed_;
  double fixed_tau_ = 0.0;  // the tau fixed_ is built for
  PeriodData fixed_data_;   // data with the phase in samples of fixed_tau_
  // write_plan's: the configuration at tau* and the answer in physical units.
  mutable PlannerConfig plan_config_;
  mutable Eigen::VectorXd plan_x_;
  PeriodData period_;       // the last solve's data
  SqpBox box_;
  LineSearchModel line_search_;
  double centre_tau_ = 0.0;
  std::vector<double> centre_theta_;  // per future foot 1..J
  Eigen::VectorXd z_, z_k_, z_new_, x_fixed_;
  solver::Result result_;
  SqpStats stats_;
  bool feasible_ = false;
  // The last accepted answer: its yaws and when it was made.
  bool has_memory_ = false;
  std::vector<double> memory_theta_;
  Eigen::VectorXd memory_z_;
  double memory_step_start_ = 0.0;
  // sqp.warm_start two_steps, (8.2)-(8.3): the answers of the last 2 N_s
  // accepted problems, a ring; the oldest is the problem two physical
  // steps back.
  struct TwoStepsEntry {
    bool valid = false;
    solver::ActiveSet active_set;
    Eigen::VectorXd z;
    Footstep support;
    Eigen::Matrix<double, 6, 1> state;  // the CoM state in the support foot's frame (signature)
    int elapsed = 0;                    // samples on the support foot
    Vec2 velocity_ref = Vec2::Zero();   // in the support foot's frame, at sample 1
  };
  // The signature of `data`'s problem into e (its state, phase, reference).
  void sign(const PeriodData& data, TwoStepsEntry& e) const;
  // Sets periodic_set_ and periodic_x_ from the problem two or four steps
  // back, rotated by the support foot's yaw change (and moved with it);
  // false without one.
  bool two_steps_guess(const PeriodData& data);
  std::vector<TwoStepsEntry> two_steps_;
  int two_steps_next_ = 0;
  solver::ActiveSet periodic_set_;  // two_steps_guess's set and point
  Eigen::VectorXd periodic_x_;
  // The QP guess: the last solved QP's active set and point.
  bool has_guess_ = false;
  solver::ActiveSet guess_set_, first_guess_;  // the next QP's; the first QP's of the period
  bool first_guess_valid_ = false;
  Eigen::VectorXd guess_x_;
  // The period's first QP starts from the last QP's guess shifted by the
  // samples and steps elapsed since (SqpProblem::shift_active_set,
  // shift_point): when it was solved, its tau and feet.
  void shift_guess(const SolveClock& now);
  void note_guess(const SolveClock& now);
  double guess_stamp_ = 0.0, guess_step_start_ = 0.0;
  bool guess_fresh_ = false;  // a QP of this period solved (note_guess)
  std::vector<Vec2> guess_feet_;  // 1..J (0 unused)
  solver::ActiveSet shifted_set_;
  Eigen::VectorXd shifted_x_;
};

}  // namespace safewalk::planner
