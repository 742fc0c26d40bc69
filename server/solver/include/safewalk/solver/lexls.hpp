// safewalk::solver — dense lexicographic least-squares programming (thesis ch. 5).
//
// Problem 2 (5.8): given levels 1..P of rows  lb_i <= A_i x <= ub_i  (an
// equality has lb = ub, a one-sided row an infinite bound, a row with both
// bounds infinite is inactive and costs nothing), find x that
//
//     lex minimize ( ||v_1||^2, ..., ||v_P||^2 )
//     subject to     lb_i <= A_i x - v_i <= ub_i,
//
// i.e. minimize the violation of level 1 in the least-squares sense, then the
// violation of level 2 among the minimizers of level 1, and so on. A level may
// also carry simple bounds x_lb <= x <= x_ub (treated as rows of that level).
// Settings::regularization adds a last level  lambda * x = 0  (damping, 5.17).
//
// This header is the contract; it knows nothing about robots.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace safewalk::solver {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Outcome of a solve. NotRun until a solve has been attempted.
enum class Status : std::uint8_t {
  NotRun,          ///< no solve yet
  Solved,          ///< lexicographic optimum found (to the tolerances)
  MaxIterations,   ///< iteration or active-set-change limit hit: x is the best iterate
  TimeLimit,       ///< Settings::time_limit hit: x is the best iterate
  NumericalError,  ///< factorization broke down: x is the best iterate
  InvalidInput     ///< malformed problem: Info::message says what and where; x is zero
};

/// Lower-case name of a status ("solved", "max_iterations", ...).
const char* to_string(Status status);

/// State of one row (or one simple bound) in an active set.
enum class Bound : std::int8_t {
  Inactive = 0,  ///< the row is strictly inside its bounds (no term, no constraint)
  Lower = 1,     ///< held at lb: an equality  a x = lb  (satisfied or violated)
  Upper = 2,     ///< held at ub: an equality  a x = ub
  Equality = 3   ///< lb == ub
};

/// One priority level. Sizes: A is m x n, lb and ub have m entries; x_lb and
/// x_ub are both empty (no simple bounds) or both have n entries.
struct Level {
  Eigen::MatrixXd A;
  Eigen::VectorXd lb;
  Eigen::VectorXd ub;
  Eigen::VectorXd x_lb;
  Eigen::VectorXd x_ub;
};

/// A lexicographic problem: n variables, levels in priority order (levels[0]
/// first). Callers that solve every control period keep one Problem and
/// overwrite its entries: a Problem of unchanged sizes is reused without
/// reallocation.
struct Problem {
  int num_variables = 0;
  std::vector<Level> levels;
};

/// An active set, laid out like the problem: rows[i][r] is row r of level i;
/// bounds[i][j] is simple bound j of level i (empty when the level has none).
/// Returned by every solve; a caller may edit it (e.g. shift it by one MPC
/// sample) and pass it back as a warm start.
struct ActiveSet {
  std::vector<std::vector<Bound>> rows;
  std::vector<std::vector<Bound>> bounds;
};

/// The feasibility tolerance of one row (or simple bound, `row_norm` 1) as
/// the solver scales it: feasibility_tolerance * max(1, |a| + b), b the
/// largest magnitude of its finite bounds.
inline double row_tolerance(double feasibility_tolerance, double row_norm, double lb, double ub) {
  double b = 0.0;
  if (std::isfinite(lb)) b = std::abs(lb);
  if (std::isfinite(ub)) b = std::max(b, std::abs(ub));
  return feasibility_tolerance * std::max(1.0, row_norm + b);
}

/// The state a row starts its level in, at a point where a x = v, with the
/// guess's bound `guessed` and the row's tolerance `tol` (row_tolerance):
/// Equality when lb == ub; violated by more than tol, held at the violated
/// bound; guessed and within tol of its bound, held there; else Inactive.
inline Bound start_bound(double v, double lb, double ub, double tol, Bound guessed) {
  if (lb == ub) return Bound::Equality;
  if (v > ub + tol) return Bound::Upper;
  if (v < lb - tol) return Bound::Lower;
  if (guessed == Bound::Upper && std::isfinite(ub) && v >= ub - tol) return Bound::Upper;
  if (guessed == Bound::Lower && std::isfinite(lb) && v <= lb + tol) return Bound::Lower;
  return Bound::Inactive;
}

/// Warm start: an explicit input, never hidden state. Either pointer may be
/// null. A guess that does not fit the problem's sizes, or that is not
/// consistent with the data, is repaired (rows dropped), never trusted blindly.
struct WarmStart {
  const ActiveSet* active_set = nullptr;
  const Eigen::VectorXd* x = nullptr;
  /// Certify active_set first even when x disagrees with it on level 1 (a
  /// guess believed exact whose x is of a nearly equal problem: the
  /// planner's periodic guess). The certification checks the optimality
  /// conditions at its own point, so the answer does not depend on it; a
  /// wrong guess is repaired from its first failing level.
  bool certify = false;
};

/// Tunables, validated once (validate() / the solver's constructor).
struct Settings {
  double feasibility_tolerance = 1e-9;  ///< |violation| below this counts as satisfied (scaled by row norm)
  double dual_tolerance = 1e-9;         ///< multiplier sign threshold for deactivation
  double rank_tolerance = 1e-10;        ///< relative pivot threshold of the factorizations
  int max_iterations = 10000;           ///< iterations over all levels
  int max_active_set_changes = 10000;   ///< activations + deactivations
  double time_limit = 0.0;              ///< seconds; 0 = none
  double regularization = 0.0;          ///< damping lambda >= 0 of (5.17); 0 = no last level
  /// Problems of 2 .. identification_levels levels whose last level has at
  /// least n equalities (constraints, then an objective; or one level and
  /// the damping) first solve their weighted form, last level times
  /// identification_weight (relative to the constraint rows), by Newton's
  /// method: its point and active set start the exact cascade, which
  /// verifies or corrects them. 0 = off.
  double identification_weight = 1e-6;
  /// The most levels (the damping level counted) of a problem the
  /// identification phase applies to, >= 2. 2: two-level problems only; on
  /// the hierarchy of time (20 levels) the phase costs more than it saves
  /// (docs/performance.md, "Solver"), so more is opt-in.
  int identification_levels = 2;
  /// Info::primal_residual and Info::kkt_residual computed after every solve
  /// (no allocation). They cost two products of each level's rows with a
  /// vector (A x, A^T v) and one row per kept multiplier (measured in
  /// docs/performance.md, "Cost of Info's residuals"); false leaves both at 0.
  bool compute_residuals = true;

  /// Empty when valid, else a message naming the bad setting and its value.
  std::string validate() const;
};

struct Info {
  Status status = Status::NotRun;
  int iterations = 0;
  int activations = 0;
  int deactivations = 0;
  int active_set_changes = 0;  ///< activations + deactivations (the thesis's "factorizations")
  /// Levels of the problem whose optimum a certification of a candidate
  /// active set (the warm start's, or the identification phase's) accepted:
  /// all of them (the damping level counting as one more) when the candidate
  /// was the answer, k when the cascade repaired from level k, 0 when no
  /// certification kept a level (LexLsSolver only).
  int certified_levels = 0;
  /// Iterations of the cascade's active-set method on the levels (iterations
  /// less the certification passes and the identification phase's Newton
  /// steps): 0 when a certified candidate is the answer (LexLsSolver only).
  int level_iterations = 0;
  /// The identification phase's Newton systems (LexLsSolver only): full
  /// Cholesky factorizations of the generalized Hessian, rank-one updates
  /// and downdates of its factor by the rows that enter or leave S (instead
  /// of a factorization), and the factorizations made because a downdate
  /// lost the factor (a pivot fell below its relative floor).
  int newton_factorizations = 0;
  int newton_factor_updates = 0;
  int newton_factor_losses = 0;
  double setup_time_s = 0.0;   ///< time spent checking and preparing the problem
  double solve_time_s = 0.0;   ///< time spent iterating
  std::string message;         ///< InvalidInput: what is wrong and where; empty otherwise

  /// Primal residual of the returned x: the largest violation, divided by the
  /// row's norm, of what the levels the solve finished impose on the later
  /// ones. A row (simple bound, damping row) of such a level that the level's
  /// optimum satisfies (inside its bounds, or held at a bound with zero
  /// violation) counts its distance to [lb, ub]; a row the optimum leaves
  /// violated (and every equality) counts |a x - f|, f its value a x at that
  /// level's optimum (the fixed violations of 5.16). 0 when no level finished
  /// (InvalidInput, or a limit hit on the first level).
  double primal_residual = 0.0;
  /// KKT (optimality) residual of the returned x, recomputed from the data
  /// with the solver's multipliers: the largest over the levels k (the
  /// damping level included) of
  ///   stationarity     ||g_k + sum_j mu_kj a_j||_2 / s_k;
  ///   sign             max(0, -mu_kj) ||a_j|| / s_k for a row j held at its
  ///                    upper bound, max(0, mu_kj) ||a_j|| / s_k at its lower one;
  ///   complementarity  |mu_kj| ||a_j|| / s_k * |a_j x - b_j| / max(1, ||a_j|| + |b_j|)
  ///                    for a row j held at its bound b_j;
  /// where g_k = sum_r v_kr a_r over level k's rows (v_k the violations of
  /// (5.8b) at x), s_k = 1 + sum_r |v_kr| ||a_r|| (the scale of the tests'
  /// independent KKT check), and mu_kj the multipliers the solve found for
  /// level k of the rows j of earlier levels it held (free, no sign, for rows
  /// those levels left violated and for equalities; held rows with a wrong
  /// sign make the level not optimal). A level the solve did not finish has
  /// no multipliers (mu = 0). Both residuals are LexLsSolver's: they are 0
  /// with Settings::compute_residuals false and in CascadeSolver's results.
  double kkt_residual = 0.0;
};

struct Result {
  Eigen::VectorXd x;
  /// violation[i] = A_i x - clamp(A_i x, lb_i, ub_i): the v_i of (5.8b).
  std::vector<Eigen::VectorXd> violation;
  /// bound_violation[i]: the same for the simple bounds of level i (empty if none).
  std::vector<Eigen::VectorXd> bound_violation;
  /// squared_norm[i] = ||v_i||^2 + ||bound_violation_i||^2.
  std::vector<double> squared_norm;
  ActiveSet active_set;
  Info info;
};

/// Checks sizes, NaN/inf in A and in finite bounds, lb > ub. Empty when the
/// problem is well formed, else e.g. "level 2 row 7: lb (3) > ub (1)".
/// Indices are 0-based, as in problem.levels[2].lb[7]; simple bounds are named
/// "level i bound j". lb = +inf or ub = -inf is invalid; both infinite = free row.
std::string check_problem(const Problem& problem);

/// Recomputes violations and squared norms of x for the problem (no solve).
void evaluate(const Problem& problem, const Eigen::VectorXd& x, Result& result);

/// The fast solver. Buffers are sized by the first solve of a given shape (or
/// by reserve()); later solves of problems no larger do not allocate.
/// Deterministic: identical inputs give bit-identical outputs.
///
/// Movable, not copyable. A moved-from solver holds nothing: solve() and
/// reserve() throw std::logic_error (naming the function), settings() returns
/// default Settings and result() an empty Result (Status::NotRun); destroying
/// it or move-assigning a solver to it makes it usable again.
class LexLsSolver {
 public:
  /// Throws std::invalid_argument when settings.validate() is not empty.
  explicit LexLsSolver(const Settings& settings = {});
  ~LexLsSolver();
  LexLsSolver(LexLsSolver&&) noexcept;
  LexLsSolver& operator=(LexLsSolver&&) noexcept;

  /// Sizes every buffer for problems up to n variables and rows_per_level.
  void reserve(int num_variables, const std::vector<int>& rows_per_level);

  /// Solves; never throws on bad data (InvalidInput instead).
  const Result& solve(const Problem& problem, const WarmStart& warm_start = {});

  /// Sets the work limits of the next solves (Settings::max_iterations and
  /// max_active_set_changes), e.g. what is left of a budget that several
  /// solves share. Throws std::invalid_argument when the settings with them
  /// are not valid (max_iterations < 1, max_active_set_changes < 0), and
  /// std::logic_error on a moved-from solver.
  void set_work_limits(int max_iterations, int max_active_set_changes);

  const Settings& settings() const;
  const Result& result() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reference implementation of Algorithm 1 (cascade of QPs): one QP per level
/// with the earlier levels' optimal violations fixed (5.16). Slow, simple,
/// used as the tests' oracle. Same Settings/Result contract.
class CascadeSolver {
 public:
  explicit CascadeSolver(const Settings& settings = {});
  const Result& solve(const Problem& problem, const WarmStart& warm_start = {});
  const Result& result() const { return result_; }

 private:
  Settings settings_;
  Result result_;
};

}  // namespace safewalk::solver
