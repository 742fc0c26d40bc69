// LexLsSolver's implementation (internal to safewalk::solver): a cascade of
// level least-squares problems (Algorithm 1 of the thesis (Bohórquez Dorante,
// 2018)), each solved exactly by a primal active-set method in a null-space
// basis, with the earlier levels' optimal sets carried as hard constraints and
// the whole working set passed from level to level and from solve to solve
// (warm start).
//
// Level k, at x feasible for levels < k:   minimize  sum_r dist(a_r x, [lb_r, ub_r])^2
//   - S  (rows of level k held at a bound): least-squares terms a_r x = b_r;
//     the multiplier of such a row is its residual (it leaves S when the
//     residual points inside the bounds).
//   - W  (rows of earlier levels held at a bound): equality constraints with
//     sign-checked multipliers. Rows whose optimal violation was nonzero are
//     fixed at their value (the minimizers of that level, 5.16) and never leave.
//   - the other rows of levels <= k are blocking constraints of the step.
//
// One concern a file:
//   workspace.hpp / .cpp    the preallocated buffers
//   problem_layout.cpp      the flattened rows of a problem, the active set written back
//   working_set.cpp         W and S: insertion, deletion, sync, their updated QRs
//   least_squares.cpp       the dense solves of a step (S's fast path, the COD, reductions)
//   level_solve.cpp         one level's active-set iterations (run_level)
//   identification.cpp      the weighted Newton phase (the constraint levels, then an objective)
//   certification.cpp       certification of a candidate active set
//   residuals.cpp           Info's primal and KKT residuals of the returned point
//   lexls_solver.cpp        the driver (LexLsSolver::solve) and the public class
#pragma once

#include "safewalk/solver/lexls.hpp"

#include "constants.hpp"
#include "workspace.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cmath>
#include <limits>

namespace safewalk::solver {

using detail::RowState;

struct LexLsSolver::Impl : detail::Workspace {
  using Clock = std::chrono::steady_clock;

  Settings settings;
  Result result;

  // ---- problem layout (one entry per internal level; the regularization
  // level, when present, is the last one) ----
  const Problem* problem = nullptr;
  int n = 0;
  int num_levels = 0;        ///< internal levels (problem levels + regularization)
  std::vector<int> offset;   ///< first flattened row of each level; offset[num_levels] = total
  std::vector<int> rows_a;   ///< rows of A per level
  std::vector<int> rows_b;   ///< simple-bound rows per level
  std::vector<double> unit;  ///< coefficient of the simple-bound rows (1, or lambda)
  int levels_done = 0;       ///< levels whose optimum the solve reached (Info's residuals)

  // ---- state of W and S's factorizations (buffers in the Workspace) ----
  int wf = 0;              ///< fixed rows among wqr's columns (they come first)
  int s_level = -1;        ///< level sqr describes (-1: none)
  bool s_current = false;  ///< sqr factorizes exactly this iteration's S (its fast path was taken)

  // ---- identification phase ----
  bool ro_ready = false;         ///< Ro, co describe the whole last level of this solve
  int hchg_count = 0;            ///< rows in hchg (-1: H holds the Hessian, to be factorized)
  int hs_cols = 0;               ///< rows of S in hS at this Newton step
  int probe_limit = 0;           ///< iterations allowed to the probe of a warm first level
  bool probe_exhausted = false;  ///< the probe stopped at probe_limit

  Clock::time_point t_start;
  Status status = Status::NotRun;

  static double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // ---- rows (inline: the iteration's inner loops) ----

  /// Level k's row r of A, or its simple-bound row, into out (n entries).
  void load_row(int gi, double* out) const {
    const double* row = rows_t.data() + static_cast<std::ptrdiff_t>(gi) * rows_t.outerStride();
    std::copy_n(row, n, out);
  }

  /// ax or ap of every row of level k for the vector v.
  void level_product(int k, const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd& out) const {
    const int o = offset[k];
    if (rows_a[k] > 0) out.segment(o, rows_a[k]).noalias() = problem->levels[k].A * v.head(n);
    if (rows_b[k] > 0) out.segment(o + rows_a[k], rows_b[k]) = unit[k] * v.head(n);
  }

  /// The value a held row is held at (0 for a row that is not held).
  /// End of a level (5.16): a held row that is an equality, or that its
  /// level's optimum leaves off its bound, is fixed at its value a x.
  void fix_if_off_bound(int gi) {
    const RowState s = state[gi];
    if (s == RowState::Equal ||
        ((s == RowState::Lower || s == RowState::Upper) && std::abs(ax[gi] - bound_of(gi)) > tol[gi])) {
      state[gi] = RowState::Fixed;
      fixed[gi] = ax[gi];
    }
  }

  double bound_of(int gi) const {
    switch (state[gi]) {
      case RowState::Lower: case RowState::Equal: return lo[gi];
      case RowState::Upper: return hi[gi];
      case RowState::Fixed: return fixed[gi];
      default: return 0.0;
    }
  }

  /// Residual of row gi at value v: v - bound when outside, else 0.
  double residual_at(int gi, double v) const {
    if (v > hi[gi]) return v - hi[gi];
    if (v < lo[gi]) return v - lo[gi];
    return 0.0;
  }

  /// The guess for row r of level k (Inactive when the guess does not fit the problem's shape).
  Bound guessed(int k, int r, const ActiveSet* guess) const {
    if (guess == nullptr || k >= static_cast<int>(problem->levels.size())) return Bound::Inactive;
    if (r < rows_a[k]) {
      if (static_cast<int>(guess->rows.size()) > k && static_cast<int>(guess->rows[k].size()) == rows_a[k])
        return guess->rows[k][r];
    } else if (static_cast<int>(guess->bounds.size()) > k &&
               static_cast<int>(guess->bounds[k].size()) == rows_b[k]) {
      return guess->bounds[k][r - rows_a[k]];
    }
    return Bound::Inactive;
  }

  /// Holds row gi at state s (Lower, Upper or Equal), recording the bound.
  void hold(int gi, RowState s) {
    state[gi] = s;
    held[gi] = detail::bound_of_state(s);
  }

  /// True (and status set, or probe_exhausted) when an iteration budget is spent.
  bool out_of_budget();

  // ---- driver (lexls_solver.cpp) ----
  const Result& solve(const Problem& pb, const WarmStart& ws);
  const Result& invalid_input(const Problem& pb, std::string msg);
  void start_point(const WarmStart& ws);
  /// The first level still to solve after the warm start, certification and identification.
  int warm_start(const WarmStart& ws, bool& identified);
  int probe_first_level(const WarmStart& ws);
  /// The cascade from level k0; returns the levels whose optimum it reached.
  int run_levels(int k0, const ActiveSet* guess);
  void write_result(const Problem& pb);

  // ---- problem layout (problem_layout.cpp) ----
  /// Lays out the problem; no allocation when within capacity.
  void prepare(const Problem& pb);
  /// The rows' states as prepare() leaves them (a restart of the same problem);
  /// keep_s: the first level's QR of S (sqr) is kept.
  void restart(bool keep_s);
  void load_level_bounds(int k);
  void init_level_rows(int k);
  void write_active_set();

  // ---- working set (working_set.cpp) ----
  void w_delete(int pos);
  bool w_insert(int gi, int pos, bool fixed_row);
  bool w_insert_fixed_at_full_rank(int gi);
  void w_drop_dependent_after(int pos);
  bool adopt_s_as_w(int first_k);
  void w_sync(int first_k);
  void s_sync(int k, int q);
  bool s_try_insert(int gi);

  // ---- dense least squares (least_squares.cpp) ----
  double condition_estimate(const Eigen::Ref<const Eigen::MatrixXd>& R, int r);
  bool s_solve(int k, int q);
  void s_correct_dependent(int q, int r, int nd);
  void cod_solve(int qm, int d, double abs_tol);
  void reduce_equalities(int k, int q0);
  static bool cholesky_in_place(Eigen::Ref<Eigen::MatrixXd> Hm);

  // ---- one level (level_solve.cpp) ----
  bool start_level(int k, const ActiveSet* guess);
  RowState start_state(int k, int r, const ActiveSet* guess);
  void finish_level(int k);
  bool reduce_level_objective(int k);
  bool run_level(int k);
  int collect_s(int first_k, int end_k);
  void particular_step(int rank);
  void least_squares_step(int k, int q, int rank, bool reduced);
  struct Blocking {
    double alpha = 1.0;                     ///< step length
    int row = -1;                           ///< the blocking row (-1: a full step)
    RowState side = RowState::Inactive;     ///< the bound it blocks at
  };
  Blocking ratio_test(int k, int rank, double pnorm);
  void take_step(int end_k, double alpha, double pnorm);
  void activate_blocking(const Blocking& b, int first_k);
  bool release_s_rows(int q);
  double w_multipliers(int q, int rank, bool reduced);
  bool release_w_row(int q, int rank, bool reduced, int zero_steps);

  // ---- identification phase (identification.cpp) ----
  bool identification_applies() const;
  double level_weight(int k) const;
  void set_row_weights();
  void weighted_product(bool with_last, const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::VectorXd& out) const;
  void reduce_last_level();
  bool identification_eps(int m0, double& eps_final) const;
  void set_objective_hessian(double eps);
  int newton_system(int it, int m0, int m1, double eps, bool refactor, const ActiveSet* guess);
  void hessian_to_h();
  bool newton_direction(int m0, double eps);
  bool update_factor(int m0, double eps);
  static bool cholesky_rank_one(Eigen::Ref<Eigen::MatrixXd> L, Eigen::Ref<Eigen::VectorXd> v, double sigma);
  double newton_step_length(int m0, int m1, double eps);
  bool identify(const ActiveSet* guess);
  void write_identified_set();
  /// phi' of the line search at a trial step, its one-sided slopes and the nearest breakpoints.
  struct LineSearchPoint {
    double dphi = 0.0;  ///< phi'(alpha)
    double sl = 0.0;    ///< slope of phi' left of alpha
    double sr = 0.0;    ///< slope of phi' right of alpha
    double bl = 0.0;    ///< the nearest breakpoint below alpha (0: none)
    double bh = 0.0;    ///< the nearest breakpoint above alpha (inf: none)
  };
  // (inlined into exact_line_search, its only caller: its loop is the phase's hottest)
  template <bool kWeighted>
  [[gnu::always_inline]] inline void line_search_slope(int cnt, int m0, double w1, double c1, double c2,
                                                       double alpha, LineSearchPoint& pt) const;
  double exact_line_search(int m0, int m1, double w1, double c1, double c2);
  template <bool kWeighted>
  double exact_line_search_t(int m0, int m1, double w1, double c1, double c2);

  // ---- certification (certification.cpp) ----
  bool guess_is_consistent(const ActiveSet& guess);
  /// Certifies the candidate (num_levels: x is its optimum), or repairs it:
  /// returns the level the cascade continues from, with x and the earlier
  /// levels' states set (0: nothing kept, x and states as before).
  int certify(const ActiveSet& cand);
  int hold_candidate(int k, const ActiveSet& cand, std::vector<int>& out);
  int certify_levels(const ActiveSet& cand);
  bool certify_level_point(int m, int& rc);
  void certify_last_point(int m, int rc);
  bool certify_level_multipliers(int k, int m);
  void add_to_gradient(int gi, double v, double& scale);
  int certify_final_point();
  int first_level_violating(int gi);
  bool certify_multipliers(int k, double scale);
  bool wrong_sign(int r, double gscale) const;

  // ---- the cone test (cone_test.cpp): factorizations continued from level
  // to level of one certification pass ----
  void cone_reset();
  void cone_add_level(int j);
  int cone_multipliers(int k);
  int nnls(const Eigen::Ref<const Eigen::MatrixXd>& E, const Eigen::Ref<const Eigen::VectorXd>& f, int h);
  int cone_levels = 0;  ///< levels whose held rows are in CF and NE
  int cone_rf = 0;      ///< independent fixed rows in CF (its reflectors)
  int cone_nh = 0;      ///< rows at a bound in NE (its columns)
  int cone_warm = 0;    ///< passive columns of the pass's last nonnegative least squares (nn_warm)
  double cone_scale = 1.0;  ///< the level's gradient scale, the NNLS's residual tolerance's unit (certify_multipliers)
  int cert_g1 = 0, cert_g2 = 0;  ///< hold_candidate's group ends (rows to fix; guessed rows)
  void accept_certified();
  int certification_handoff(int kf);
  int recertify(int k1);
  void repair_backup(bool restore);
  const ActiveSet* repair_cand = nullptr;  ///< the candidate a failed certification is repairing (null: none)
  int recertifications = 0;               ///< recertify()'s passes in this solve
  bool prefix_feasible(int k, int j);
  void adopt_prefix(int k, int j);

  // ---- Info's residuals (residuals.cpp) ----
  void compute_residuals();
  double per_row_norm(int gi, double value) const;
  double primal_residual() const;
  double level_kkt_residual(int k);
  void store_multipliers(int k, int q, int rank, bool reduced);
};

}  // namespace safewalk::solver
