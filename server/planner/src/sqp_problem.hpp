// safewalk::planner — the QP of the nonlinear MPC (7.57) at one iterate of
// Safe SQP (thesis chapter 6, Algorithm 3; N. Bohórquez Dorante, "Design of
// safe control laws for the locomotion of biped robots", PhD thesis,
// Université Grenoble Alpes, 2018). docs/safe_sqp.md gives the design.
//
// Variables (n = 2N + 3J + 1), z = (a_x[1..N], a_y[1..N], s0_x[1..J],
// s0_y[1..J], tau, theta[1..J]): the CoM accelerations, the constant parts
// of the future feet (foot j is s_j(tau) = s0_j + the centroid of the CoP
// over the samples of step j, (7.29)-(7.32)), one sampling period tau for
// the whole horizon and one yaw per future foot. J is the planner's fixed
// count of footstep variables (problem.hpp); the feet the horizon does not
// reach are pinned as there.
//
// Levels: the hierarchy's layout of problem.hpp (level_layout), each block
// written with the safe rows of safe_rows.hpp for the trust-region box
// (tau in [tau_lo, tau_hi], theta_j in its box): F_i the CoP, CoM region,
// step placement, capture point (7.54), the rest rows (tau is a point then)
// and at i = 1 the footstep pins and the relative rotation rows; O_i the
// obstacle and the jerk-bound rows; C_i, C'_i the people. Level 0 also has
// the simple bounds of the box on tau and theta. The last level is the
// objective (7.55) linearized by Gauss-Newton (6.14)-(6.15) at the iterate:
// exact in the accelerations and feet at the iterate's tau and yaws, first
// order in tau and theta. With a point box (both intervals zero) the problem
// is the fixed-timing problem of problem.hpp in other variables: the same
// rows, the same residuals, the same solution.
#pragma once

#include "problem.hpp"
#include "safe_rows.hpp"
#include "timing_model.hpp"

#include "safewalk/planner/config.hpp"
#include "safewalk/solver/lexls.hpp"

#include <vector>

namespace safewalk::planner {

/// The trust region of one Newton iteration: the box of tau and of each
/// future foot's yaw (size J; the feet the horizon does not reach too).
struct SqpBox {
  Interval tau{0.1, 0.1};
  std::vector<Interval> theta;
};

class SqpProblem {
 public:
  /// `config` as the hierarchy's (the strategies may change terminal_rest).
  SqpProblem(const PlannerConfig& config, Hierarchy hierarchy, int person_slots);

  /// Fills every level for `data` (data.active_horizon samples constrained;
  /// data.step_elapsed counted in samples of `phase_tau`) on `box`, the
  /// objective linearized at the iterate `z` (its tau and yaws in the box).
  void build(const PeriodData& data, double phase_tau, const SqpBox& box, const Eigen::VectorXd& z);

  /// Sets the footstep schedule of `data` (build() does it too).
  void schedule(const PeriodData& data, double phase_tau);

  const solver::Problem& problem() const { return problem_; }
  Hierarchy hierarchy() const { return hierarchy_; }
  int num_variables() const { return n_; }
  int horizon() const { return N_; }
  int footstep_variables() const { return J_; }
  int person_slots() const { return P_; }
  int acc_var(int i, int axis) const { return axis * N_ + (i - 1); }         ///< a_i, i = 1..N
  int foot_var(int j, int axis) const { return 2 * N_ + axis * J_ + (j - 1); }  ///< s0_j, j = 1..J
  int tau_var() const { return 2 * N_ + 2 * J_; }
  int theta_var(int j) const { return 2 * N_ + 2 * J_ + j; }  ///< j = 1..J

  /// The schedule of the last build (samples already on the support foot).
  const SafeLayout& layout() const { return layout_; }
  /// The safe rows' input of the last build (the nonlinear violation's too).
  const SafeRowsInput& safe_input() const { return input_; }

  /// Where each row of level `level` comes from (the line-search SQP's
  /// linearization reads the step rows' places).
  const std::vector<RowTag>& tags(int level) const { return tags_[static_cast<std::size_t>(level)]; }
  /// The warm start of the first QP of a period `shift` samples after the
  /// one whose last QP gave `from`: row r of the block of sample i takes
  /// the state of the same row of sample i + shift (the last sample's for
  /// the samples entering the horizon), as the fixed-timing period's
  /// shifted guess (warm_start.hpp); the objective's rows and the simple
  /// bounds as they are. `to` = `from` when the sizes do not fit.
  void shift_active_set(const solver::ActiveSet& from, int shift, solver::ActiveSet& to) const;
  /// The rows and simple bounds of `qp` that `x` violates, as held at the
  /// violated bound (the start of the solver's identification phase from a
  /// point alone): the guess of SqpStats::factorization_lower_bound for
  /// such a start.
  static void violated_set(const solver::Problem& qp, const Eigen::VectorXd& x, solver::ActiveSet& set);
  /// The working set the solver starts `qp` from with the warm start
  /// (`guess`, `x`) outside a certification: the rows and simple bounds `x`
  /// violates (held at the violated bound) and the guessed ones at their
  /// bound at `x` (the rows' tolerance `feasibility_tolerance` scaled as
  /// the solver's); a guessed row inside its bounds at `x` is dropped by
  /// the solver without a change, so it is not in the set. `guess` nullptr:
  /// violated_set (feasibility_tolerance 0).
  static void start_set(const solver::Problem& qp, const Eigen::VectorXd& x, const solver::ActiveSet* guess,
                        double feasibility_tolerance, solver::ActiveSet& set);
  /// The point of that warm start, after build(): the accelerations shifted
  /// by `shift` samples (the last repeated), the yaws by `foot_shift` feet,
  /// tau as it is, and s0_j such that foot j is at `feet[j + foot_shift]`
  /// (the last answer's feet 1..J, index 0 unused; the last repeated).
  void shift_point(const Eigen::VectorXd& from, int shift, int foot_shift, const std::vector<Vec2>& feet,
                   Eigen::VectorXd& to) const;

  /// Max violation of the rows and simple bounds of level `level` at z.
  double level_violation(const Eigen::VectorXd& z, int level) const;
  /// The nonlinear violation G (6.44) of the last build's constraints at
  /// z's own tau and yaws.
  double nonlinear_violation(const Eigen::VectorXd& z) const;
  /// Foot j (0 = support) of z at z's tau.
  Vec2 foot(const Eigen::VectorXd& z, int j) const;
  /// z in the fixed-timing variables of ProblemBuilder at z's tau, in
  /// physical units (ProblemBuilder::physical): the jerks (a_{i+1} - a_i) /
  /// tau and the feet s_j (0 for the pinned ones). `out` sized 2N + 2J.
  void fixed_timing(const Eigen::VectorXd& z, Eigen::VectorXd& out) const;

 private:
  // An affine scalar of z: coef . z + constant.
  struct Affine {
    Eigen::RowVectorXd coef;
    double constant = 0.0;
  };

  void fill_safe_input(const PeriodData& d, const SqpBox& box);
  void start(Affine& r) const;
  // r += w q_i (axis) linearized at the iterate (exact in the variables at its tau).
  void add_output(Affine& r, const TauPolynomials& q, int i, int axis, double w) const;
  // r += w s_j (axis), s_j = s0_j + the CoP centroid of step j.
  void add_foot(Affine& r, int j, int axis, double w) const;
  void put(LevelWriter& c, const Affine& r, double lb, double ub, RowKind kind, int sample, int slot) const;
  void copy_safe(LevelWriter& c, int first, int count, RowKind kind, int sample, int slot) const;
  void write_block(const RowBlock& b, const PeriodData& d, LevelWriter& c) const;
  void write_feasibility(int i, const PeriodData& d, LevelWriter& c) const;
  void write_obstacle(int i, LevelWriter& c) const;
  void write_collision(int i, bool margin, const PeriodData& d, LevelWriter& c) const;
  void write_objectives(const PeriodData& d, LevelWriter& c) const;
  bool out_of_reach(const PeriodData& d, const PredictedPerson& p, int i, double D, double dv) const;
  int rows_of(const RowBlock& b) const;

  PlannerConfig config_;
  Hierarchy hierarchy_;
  int N_ = 0, J_ = 0, P_ = 0, n_ = 0;
  std::vector<std::vector<RowBlock>> layout_levels_;
  // Where each block starts: index group * (N + 1) + sample.
  struct BlockPlace {
    int level = -1;
    int row = 0;
  };
  std::vector<BlockPlace> block_place_;
  solver::Problem problem_;
  std::vector<std::vector<RowTag>> tags_;
  TimingPrediction pred_;
  // Of the last build.
  SafeLayout layout_{0, 1, 0};
  SafeRowsInput input_;
  // The safe rows and their workspace, one per variable count of the safe
  // rows (the feet the horizon reaches, 0..J), so that a period does not
  // resize them as the step goes on; the last build's.
  struct SafeStore {
    int variables = -1;
    SafeRows rows;
    SafeRowsWorkspace workspace;
  };
  mutable std::vector<SafeStore> stores_;
  std::size_t store_ = 0;
  SafeStore& store() const { return stores_[store_]; }
  mutable Affine scratch_;               // the row being written
  mutable Eigen::VectorXd violation_x_;  // nonlinear_violation: z in the safe rows' variables
  mutable std::vector<double> violation_theta_;
  std::vector<int> person_of_slot_;  // slot -> index in input_.people, or -1
  SqpBox box_;
  Eigen::VectorXd z_;  // the iterate of the linearization
  double tau_k_ = 0.0;
  bool rotation_ = false, duration_ = false;  // the boxes are not points: their objective rows apply
};

}  // namespace safewalk::planner
