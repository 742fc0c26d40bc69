// LexLsSolver: cascade of level least-squares problems (Algorithm 1), each
// solved exactly by a primal active-set method in a null-space basis, with
// the earlier levels' optimal sets carried as hard constraints and the whole
// working set passed from level to level and from solve to solve (warm start).
//
// Level k, at x feasible for levels < k:   minimize  sum_r dist(a_r x, [lb_r, ub_r])^2
//   - S  (rows of level k held at a bound): least-squares terms a_r x = b_r;
//     the multiplier of such a row is its residual (it leaves S when the
//     residual points inside the bounds).
//   - W  (rows of earlier levels held at a bound): equality constraints with
//     sign-checked multipliers. Rows whose optimal violation was nonzero are
//     fixed at their value (the minimizers of that level, 5.16) and never leave.
//   - the other rows of levels <= k are blocking constraints of the step.
// Each iteration: grouped pivoted QR of W^T (fixed rows first) -> particular
// step + null-space basis Z; complete orthogonal decomposition of A_S Z ->
// minimum-norm least-squares step; ratio test; multiplier test.
#include "safewalk/solver/lexls.hpp"

#include "dense_qr.hpp"
#include "updated_qr.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace safewalk::solver {

namespace {

using Clock = std::chrono::steady_clock;

enum RowState : std::int8_t {
  kFree = 0,      // both bounds infinite: never a term, never a constraint
  kInactive = 1,  // strictly inside (level k) / hard inequality not in W (levels < k)
  kLower = 2,     // held at lb: in S (level k) or W (levels < k)
  kUpper = 3,     // held at ub
  kEqual = 4,     // lb == ub, in S of its own level
  kFixed = 5      // earlier level, fixed at its optimal value (equality in W, never leaves)
};

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

struct LexLsSolver::Impl {
  Settings settings;
  Result result;

  // ---- problem layout (one entry per internal level; the regularization
  // level, when present, is the last one) ----
  const Problem* problem = nullptr;
  int n = 0;
  int num_levels = 0;  // internal levels (problem levels + regularization)
  std::vector<int> offset;   // first flattened row of each level; offset[num_levels] = total
  std::vector<int> rows_a;   // rows of A per level
  std::vector<int> rows_b;   // simple-bound rows per level
  std::vector<double> unit;  // coefficient of the simple-bound rows (1, or lambda)

  // ---- flattened per-row data ----
  Eigen::VectorXd lo, hi, rnorm, tol, ax, ap, fixed;
  std::vector<std::int8_t> state;
  std::vector<std::int8_t> held;  // Bound a fixed row was held at
  std::vector<int> row_level;

  // ---- working buffers ----
  Eigen::MatrixXd C;    // n x w: working rows of earlier levels (as columns)
  Eigen::MatrixXd Z;    // n x n: null-space basis
  Eigen::MatrixXd AST;  // n x q: rows of S (as columns)
  Eigen::MatrixXd M;    // q x n: A_S Z
  Eigen::MatrixXd T;    // n x q: second stage of the complete orthogonal decomposition
  Eigen::VectorXd tauC, tauM, tauT, norm2, orig2, work;
  Eigen::VectorXi permC, permM, permT;
  Eigen::VectorXd x, p, ppart, cres, t, delta, g, y, resS, tmp;
  std::vector<int> widx, sidx;
  Eigen::MatrixXd SR;   // q x n: A_S of a level whose S is all equalities (reduced once to R)
  Eigen::VectorXd cS, tauS;
  Eigen::VectorXi permS;

  // ---- W = the working rows of earlier levels, as an updated QR of their
  // transposes (fixed rows first, wf of them, then held rows); Z = the last
  // n - rank columns of its Q. Kept from iteration to iteration and from level
  // to level of one solve. ----
  detail::UpdatedQR wqr;
  std::vector<char> implied;      // fixed row dependent on the other fixed rows (not a column)
  int wf = 0;
  // ---- S of a level without W (Z = I): its rows' QR, updated from iteration
  // to iteration; rows that depend on the factorized ones are kept apart ----
  detail::UpdatedQR sqr;
  std::vector<char> sdep;         // row of S that depends on sqr's rows
  std::vector<int> didx;          // those rows, this iteration
  std::vector<char> sflag;        // row in S this iteration
  std::vector<int> sord;          // row -> its index in sidx
  Eigen::MatrixXd G, B;           // stacked [B; I] of the dependent rows' correction; B, one column per dependent row
  int s_level = -1;               // level sqr describes (-1: none)
  bool s_current = false;         // sqr factorizes exactly this iteration's S (its fast path was taken)

  // ---- identification phase of two-level problems (constraints, then an
  // all-equality objective): Ro, co = the objective reduced to n rows ----
  Eigen::MatrixXd Ro, H, H0, Hs;
  Eigen::VectorXd lsu, lsl;           // breakpoints of the line search's rows
  Eigen::VectorXd co, hg, hp, hr;
  bool ro_ready = false;              // Ro, co describe the last level of this solve
  ActiveSet id_guess;                 // the phase's active set, handed to the cascade
  int probe_limit = 0;                // iterations allowed to the probe of a warm first level
  bool probe_exhausted = false;

  int cap_n = -1, cap_rows = -1, cap_level = -1;

  Clock::time_point t_start;
  Status status = Status::NotRun;

  void ensure_capacity(int nv, int total_rows, int max_level_rows) {
    if (nv <= cap_n && total_rows <= cap_rows && max_level_rows <= cap_level) return;
    cap_n = std::max(nv, cap_n);
    cap_rows = std::max(total_rows, cap_rows);
    cap_level = std::max(max_level_rows, cap_level);
    const int N = cap_n, R = std::max(cap_rows, 1), Q = std::max(cap_level, 1);
    const int W = std::max({N, R, Q}) + 1;
    lo.resize(R); hi.resize(R); rnorm.resize(R); tol.resize(R); ax.resize(R); ap.resize(R); fixed.resize(R);
    state.resize(R); held.resize(R); row_level.resize(R);
    C.resize(N, R); Z.resize(N, N); AST.resize(N, Q); M.resize(Q, N); T.resize(N, Q);
    tauC.resize(W); tauM.resize(W); tauT.resize(W); norm2.resize(W); orig2.resize(W); work.resize(2 * W + 2);
    permC.resize(W); permM.resize(W); permT.resize(W);
    x.resize(N); p.resize(N); ppart.resize(N); cres.resize(W); t.resize(W); delta.resize(N); g.resize(N);
    y.resize(W); resS.resize(W); tmp.resize(W);
    widx.resize(R); sidx.resize(Q);
    SR.resize(Q, N); cS.resize(Q); tauS.resize(W); permS.resize(W);
    wqr.reserve(N, R); implied.resize(R);
    sqr.reserve(N, R); sdep.resize(R); didx.resize(R); G.resize(2 * N + 1, N + 1); B.resize(N, R);
    sflag.assign(R, 0); sord.resize(R);
    Ro.resize(N, N); H.resize(N, N); H0.resize(N, N); Hs.resize(N, N); lsu.resize(R); lsl.resize(R);
    co.resize(N); hg.resize(N); hp.resize(N); hr.resize(N);
    id_guess.rows.resize(2);
    id_guess.bounds.resize(2);
    for (int k = 0; k < 2; ++k) {
      id_guess.rows[k].reserve(R);
      id_guess.bounds[k].reserve(R);
    }
  }

  // Level k's row r of A, or its simple-bound row.
  void load_row(int gi, double* out) const {
    const int k = row_level[gi];
    const int r = gi - offset[k];
    if (r < rows_a[k]) {
      const Eigen::MatrixXd& A = problem->levels[k].A;
      for (int j = 0; j < n; ++j) out[j] = A(r, j);
    } else {
      for (int j = 0; j < n; ++j) out[j] = 0.0;
      out[r - rows_a[k]] = unit[k];
    }
  }

  // ax or ap of every row of level k for the vector v.
  void level_product(int k, const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
    const int o = offset[k];
    if (rows_a[k] > 0) out.segment(o, rows_a[k]).noalias() = problem->levels[k].A * v.head(n);
    if (rows_b[k] > 0) out.segment(o + rows_a[k], rows_b[k]) = unit[k] * v.head(n);
  }

  double bound_of(int gi) const {
    switch (state[gi]) {
      case kLower: case kEqual: return lo[gi];
      case kUpper: return hi[gi];
      case kFixed: return fixed[gi];
      default: return 0.0;
    }
  }

  // Lays out the problem; no allocation when within capacity.
  // keep_s: the first level's QR of S (sqr) is kept (a restart of the same problem).
  void prepare(const Problem& pb, bool keep_s = false) {
    problem = &pb;
    n = pb.num_variables;
    const int P = static_cast<int>(pb.levels.size());
    const bool reg = settings.regularization > 0.0;
    num_levels = P + (reg ? 1 : 0);
    offset.resize(num_levels + 1);
    rows_a.resize(num_levels);
    rows_b.resize(num_levels);
    unit.resize(num_levels);
    int total = 0, max_level = 0;
    for (int k = 0; k < num_levels; ++k) {
      offset[k] = total;
      if (k < P) {
        rows_a[k] = static_cast<int>(pb.levels[k].A.rows());
        rows_b[k] = static_cast<int>(pb.levels[k].x_lb.size());
        unit[k] = 1.0;
      } else {
        rows_a[k] = 0;
        rows_b[k] = n;
        unit[k] = settings.regularization;
      }
      total += rows_a[k] + rows_b[k];
      max_level = std::max(max_level, rows_a[k] + rows_b[k]);
    }
    offset[num_levels] = total;
    ensure_capacity(n, total, max_level);
    for (int k = 0; k < num_levels; ++k) {
      const int o = offset[k];
      if (k < P) {
        const Level& L = pb.levels[k];
        if (rows_a[k] > 0) {
          lo.segment(o, rows_a[k]) = L.lb;
          hi.segment(o, rows_a[k]) = L.ub;
          rnorm.segment(o, rows_a[k]) = L.A.rowwise().norm();
        }
        if (rows_b[k] > 0) {
          lo.segment(o + rows_a[k], rows_b[k]) = L.x_lb;
          hi.segment(o + rows_a[k], rows_b[k]) = L.x_ub;
          rnorm.segment(o + rows_a[k], rows_b[k]).setConstant(1.0);
        }
      } else {
        lo.segment(o, n).setZero();
        hi.segment(o, n).setZero();
        rnorm.segment(o, n).setConstant(unit[k]);
      }
      for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
        const int gi = o + r;
        row_level[gi] = k;
        const bool free = lo[gi] == -kInfinity && hi[gi] == kInfinity;
        state[gi] = free ? kFree : kInactive;
        held[gi] = static_cast<std::int8_t>(Bound::Inactive);
        double b = 0.0;
        if (std::isfinite(lo[gi])) b = std::abs(lo[gi]);
        if (std::isfinite(hi[gi])) b = std::max(b, std::abs(hi[gi]));
        tol[gi] = settings.feasibility_tolerance * std::max(1.0, rnorm[gi] + b);
        implied[gi] = 0;
        sdep[gi] = 0;
      }
    }
    wqr.reset(n);
    wf = 0;
    s_current = false;
    if (!keep_s) {
      sqr.reset(n);
      s_level = -1;
    }
  }

  bool out_of_budget() {
    if (result.info.iterations >= probe_limit) {
      probe_exhausted = true;
      return true;
    }
    if (result.info.iterations >= settings.max_iterations ||
        result.info.activations + result.info.deactivations >= settings.max_active_set_changes) {
      status = Status::MaxIterations;
      return true;
    }
    if (settings.time_limit > 0.0 && seconds_since(t_start) > settings.time_limit) {
      status = Status::TimeLimit;
      return true;
    }
    return false;
  }

  // The guess for row r of level k (Inactive when the guess does not fit the problem's shape).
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

  // Initial S of level k: equalities, rows violated at x, rows guessed active
  // that are at their bound at x (a guessed row strictly inside is left to
  // the ratio test: pulling it to its bound would be an artificial target).
  // Returns true when some S row has a nonzero residual (the level needs work).
  bool start_level(int k, const ActiveSet* guess) {
    level_product(k, x, ax);
    bool work_needed = false;
    for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
      const int gi = offset[k] + r;
      if (state[gi] == kFree) continue;
      std::int8_t s = kInactive;
      if (lo[gi] == hi[gi]) {
        s = kEqual;
      } else {
        const Bound gb = guessed(k, r, guess);
        if (ax[gi] > hi[gi] + tol[gi]) {
          s = kUpper;
          if (gb != Bound::Upper) ++result.info.activations;
        } else if (ax[gi] < lo[gi] - tol[gi]) {
          s = kLower;
          if (gb != Bound::Lower) ++result.info.activations;
        } else if (gb == Bound::Upper && std::isfinite(hi[gi]) && ax[gi] >= hi[gi] - tol[gi]) {
          s = kUpper;  // guessed and at its bound: held there
        } else if (gb == Bound::Lower && std::isfinite(lo[gi]) && ax[gi] <= lo[gi] + tol[gi]) {
          s = kLower;
        }
      }
      state[gi] = s;
      if (s != kInactive) {
        held[gi] = static_cast<std::int8_t>(s == kLower ? Bound::Lower : s == kUpper ? Bound::Upper : Bound::Equality);
        if (std::abs(ax[gi] - bound_of(gi)) > tol[gi]) work_needed = true;
      }
    }
    return work_needed;
  }

  // Level k done: rows with a nonzero optimal violation (and equalities) are
  // fixed at their value; rows held at a bound with zero violation stay in W.
  void finish_level(int k) {
    level_product(k, x, ax);
    for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
      const int gi = offset[k] + r;
      const std::int8_t s = state[gi];
      if (s == kEqual || ((s == kLower || s == kUpper) && std::abs(ax[gi] - bound_of(gi)) > tol[gi])) {
        state[gi] = kFixed;
        fixed[gi] = ax[gi];
      }
    }
  }

  // ---- updates of the QR of W ----

  void w_delete(int pos) {
    wqr.erase(pos);
    if (pos < wf) --wf;
  }

  // Inserts row gi as column pos. The columns that then depend on the columns
  // before them leave: the new one (returns false), later held rows (dropped:
  // the repair) or later fixed rows (implied by the others).
  bool w_insert(int gi, int pos, bool fixed_row) {
    if (wqr.size() == n) {
      // Full rank: a held row depends on the columns; a fixed row may not
      // depend on the fixed ones alone: take the held columns out, insert it,
      // and put them back (those that now depend leave).
      if (!fixed_row || wf == n) return false;
      int nh = 0;
      for (int j = wf; j < wqr.size(); ++j) widx[nh++] = wqr.id(j);
      while (wqr.size() > wf) w_delete(wqr.size() - 1);
      const bool ok = w_insert(gi, wf, true);
      for (int i = 0; i < nh; ++i)
        if (!w_insert(widx[i], wqr.size(), false)) {
          state[widx[i]] = kInactive;
          ++result.info.deactivations;
        }
      return ok;
    }
    load_row(gi, tmp.data());
    wqr.insert(tmp.data(), gi, pos);
    if (fixed_row) ++wf;
    if (std::abs(wqr.diagonal(pos)) <= settings.rank_tolerance * rnorm[gi]) {
      w_delete(pos);
      return false;
    }
    for (int j = pos + 1; j < wqr.size();) {
      const int gj = wqr.id(j);
      if (std::abs(wqr.diagonal(j)) > settings.rank_tolerance * rnorm[gj]) {
        ++j;
        continue;
      }
      w_delete(j);
      if (state[gj] == kFixed) {
        implied[gj] = 1;
      } else {
        state[gj] = kInactive;
        ++result.info.deactivations;
      }
    }
    return true;
  }

  // The first level that fixed nothing (every row of S held at its bound
  // with zero violation: a feasible level, e.g. a walk with nobody near)
  // hands its QR of S over as the QR of W: the same rows, factorized by the
  // same rank test, and well conditioned (s_solve's estimate, else its fast
  // path is not taken). Saves refactorizing them row by row. False when
  // anything differs; then w_sync builds W.
  bool adopt_s_as_w(int first_k) {
    if (first_k == 0 || wqr.size() != 0 || !s_current || s_level != row_level[first_k - 1]) return false;
    int held_rows = 0;
    for (int gi = 0; gi < first_k; ++gi) {
      const std::int8_t s = state[gi];
      if (s == kFixed || s == kEqual || sdep[gi]) return false;
      if (s == kLower || s == kUpper) {
        if (sqr.position(gi) < 0) return false;
        ++held_rows;
      }
    }
    if (held_rows != sqr.size()) return false;
    std::swap(wqr, sqr);
    sqr.reset(n);
    s_level = -1;
    s_current = false;
    return true;
  }

  // Brings the factorization up to date with the rows of levels < k that a
  // finished level fixed or left held.
  void w_sync(int first_k) {
    for (int gi = 0; gi < first_k; ++gi)
      if (state[gi] == kFixed && wqr.position(gi) < 0 && !implied[gi] && !w_insert(gi, wf, true)) implied[gi] = 1;
    for (int gi = 0; gi < first_k; ++gi)
      if ((state[gi] == kLower || state[gi] == kUpper) && wqr.position(gi) < 0 && !w_insert(gi, wqr.size(), false)) {
        state[gi] = kInactive;
        ++result.info.deactivations;
      }
  }

  // Estimate of ||R|| ||R^-1|| for the leading r x r upper-triangular R of A
  // (LINPACK: R^T u = e with the signs of e chosen to make u grow, then R v = u;
  // O(r^2); uses resS). An unpivoted QR hides ill-conditioning in its diagonal.
  double condition_estimate(const Eigen::Ref<const Eigen::MatrixXd>& R, int r) {
    double rmax = 0.0;
    for (int j = 0; j < r; ++j) rmax = std::max(rmax, R.col(j).head(j + 1).norm());
    for (int i = 0; i < r; ++i) {
      double s_i = 0.0;
      for (int j = 0; j < i; ++j) s_i += R(j, i) * resS[j];
      const double e = s_i >= 0.0 ? 1.0 : -1.0;  // |e - s_i| as large as possible
      resS[i] = (e - s_i) / R(i, i);
    }
    const double unorm = resS.head(r).norm();
    detail::solve_r(R, r, resS.data());
    return rmax * resS.head(r).norm() / std::max(unorm, 1e-300);
  }

  // Minimum-norm least-squares solution delta of A_S delta = t at a level
  // without W (Z = I), from the updated QR of the independent rows I of S
  // (A_I^T = Q1 R), kept from iteration to iteration of the level. A row d
  // that depends on them (a_d = A_I^T b_d, b_d = R^-1 Q1^T a_d) enters through
  // y = A_I delta: minimize ||y - t_I||^2 + sum_d (b_d . y - t_d)^2, solved as
  // y = t_I + B w with w from a stacked least-squares problem in nd unknowns,
  // then delta = Q1 R^-T y. The rows of S are the columns of ASt, the targets
  // t. Returns false (the caller's pivoted factorization is used) when R is
  // too ill-conditioned for B.
  bool s_solve(int k, int q) {
    const double rank_tol = settings.rank_tolerance;
    if (s_level != k) {
      sqr.reset(n);
      for (int gi = offset[k]; gi < offset[k + 1]; ++gi) sdep[gi] = 0;
      s_level = k;
    }
    auto ASt = AST.block(0, 0, n, q);
    for (int i = 0; i < q; ++i) {
      sflag[sidx[i]] = 1;
      sord[sidx[i]] = i;
    }
    // Rows that left S.
    bool erased = false;
    for (int j = sqr.size() - 1; j >= 0; --j)
      if (!sflag[sqr.id(j)]) {
        sqr.erase(j);
        erased = true;
      }
    for (int gi = offset[k]; gi < offset[k + 1]; ++gi)
      if (sdep[gi] && !sflag[gi]) sdep[gi] = 0;
    auto try_insert = [&](int gi) {
      if (sqr.size() == n) return false;
      const int j = sqr.size();
      sqr.insert(ASt.col(sord[gi]).data(), gi, j);
      if (std::abs(sqr.diagonal(j)) > rank_tol * rnorm[gi]) return true;
      sqr.erase(j);
      return false;
    };
    // Dependent rows may have become independent; then the new rows.
    if (erased)
      for (int i = 0; i < q; ++i)
        if (sdep[sidx[i]] && try_insert(sidx[i])) sdep[sidx[i]] = 0;
    for (int i = 0; i < q; ++i) {
      const int gi = sidx[i];
      if (sqr.position(gi) < 0 && !sdep[gi] && !try_insert(gi)) sdep[gi] = 1;
    }
    for (int i = 0; i < q; ++i) sflag[sidx[i]] = 0;

    const int r = sqr.size();
    const auto Q1 = sqr.Q().leftCols(r);
    int nd = 0;
    for (int i = 0; i < q; ++i)
      if (sdep[sidx[i]]) didx[nd++] = sidx[i];
    for (int j = 0; j < r; ++j) y[j] = t[sord[sqr.id(j)]];
    // R must be well conditioned: for B = R^-1 Q1^T A_D to be accurate, and
    // because the pivoted path cuts directions below rank_tolerance times
    // the largest row (a threshold this row-by-row factorization does not
    // apply). Its diagonal does not tell (an unpivoted QR hides
    // ill-conditioning), so ||R^-1|| is estimated (LINPACK: R^T u = e with
    // the signs of e chosen to make u grow, then R v = u). Too large: the
    // pivoted path takes this iteration (a cycle of 1e7-long steps was seen
    // with a diagonal ratio of 6e-6 and a true condition number of 1e12).
    // 1e6: with 1e8 (without dependent rows) the closed-loop MPC test saw
    // wrong optima (KKT residual 1e-2); the pivoted path's rank decisions then matter.
    if (r > 0 && !(condition_estimate(sqr.R(), r) <= 1e6)) return false;
    if (nd > 0 && r > 0) {
      if (nd > n) return false;
      auto Bd = B.block(0, 0, r, nd);
      for (int j = 0; j < nd; ++j) {
        Bd.col(j).noalias() = Q1.transpose() * ASt.col(sord[didx[j]]);
        detail::solve_r(sqr.R(), r, Bd.col(j).data());
      }
      // y = t_I + B w, w = argmin ||B w + t_I||^2 + ||w - t_D||^2 (a stacked
      // least-squares problem whose singular values are >= 1).
      auto St = G.block(0, 0, r + nd, nd);
      St.topRows(r) = Bd;
      St.bottomRows(nd).setIdentity();
      for (int j = 0; j < r; ++j) resS[j] = -y[j];
      for (int j = 0; j < nd; ++j) resS[r + j] = t[sord[didx[j]]];
      detail::householder_qr(St, 0, 0.0, 0.0, false, tauT.head(nd), permT.head(nd), norm2.head(nd), orig2.head(nd),
                             work.data());
      detail::apply_qt(St, tauT.head(nd), nd, resS.head(r + nd), work.data());
      detail::solve_r(St, nd, resS.data());
      y.head(r).noalias() += Bd * resS.head(nd);
    }
    detail::solve_rt(sqr.R(), r, y.data());
    if (r > 0)
      delta.head(n).noalias() = Q1 * y.head(r);
    else
      delta.head(n).setZero();
    return true;
  }

  // Minimum-norm least-squares solution delta (d entries) of M delta = t, M
  // the leading qm x d block of M and t the first qm entries of t (both
  // overwritten): column-pivoted QR (rank threshold rank_tolerance relative to
  // the columns, abs_tol absolute) + a second orthogonal stage when rank
  // deficient (complete orthogonal decomposition).
  void cod_solve(int qm, int d, double abs_tol) {
    auto Md = M.block(0, 0, qm, d);
    const int r2 = detail::householder_qr(Md, d, settings.rank_tolerance, abs_tol, true, tauM.head(d), permM.head(d),
                                          norm2.head(d), orig2.head(d), work.data());
    detail::apply_qt(Md, tauM.head(d), r2, t.head(qm), work.data());
    delta.head(d).setZero();
    if (r2 == d) {
      detail::solve_r(Md, r2, t.data());
      for (int i = 0; i < d; ++i) delta[permM[i]] = t[i];
    } else if (r2 > 0) {
      // [R11 R12]^T = Q2 [U; 0], solve U^T y = c, delta = P Q2 [y; 0].
      auto Tt = T.block(0, 0, d, r2);
      Tt = Md.topRows(r2).template triangularView<Eigen::Upper>().transpose();
      detail::householder_qr(Tt, r2, 0.0, 0.0, false, tauT.head(r2), permT.head(r2), norm2.head(r2), orig2.head(r2),
                             work.data());
      y.head(d).setZero();
      y.head(r2) = t.head(r2);
      detail::solve_rt(Tt, r2, y.data());
      detail::apply_q(Tt, tauT.head(r2), r2, y.head(d), work.data());
      for (int i = 0; i < d; ++i) delta[permM[i]] = y[i];
    }
  }

  // ---- identification phase (two-level problems) ----
  //
  // A problem of two levels, constraints then an objective with at least n
  // equalities (Hierarchy 1: feasibility and collisions, then the walk's
  // objectives and the soft comfort rows), is first solved in its weighted form
  //   F(x) = 1/2 sum_{r in level 1} dist(a_r x, [lb_r, ub_r])^2
  //        + eps/2 (||Ro x - co||^2 + sum_{r in level 2, inequality} dist(a_r x, [lb_r, ub_r])^2)
  // (Ro, co: the objective's equalities reduced to n rows), which is strictly
  // convex, C1 and piecewise quadratic in x alone, by Newton's method with an
  // exact line search (the generalized Hessian sum_S w_r a_r a_r^T + eps
  // Ro^T Ro, S = the rows violated at x, w_r = 1 or eps). For a small eps its minimizer violates exactly the rows
  // the lexicographic optimum holds at a bound (violated ones, and the ones
  // the objective pushes against); that set and the point start the exact
  // cascade, which verifies (or corrects) them in a few iterations. The
  // active-set walk of the cascade from the shifted guess alone made some 30
  // blocked steps on the first level (minimum-norm steps of up to 1e5 on
  // slightly violated guessed rows) and undid them in 50-60 on the second.
  // identify() returns false when the phase does not apply (the cascade then
  // starts from the caller's guess, as without it); a phase stopped early
  // (iteration budget, a singular objective) still hands over its point,
  // where F is lower than at the start. Its Newton steps count as iterations
  // and its changes of S as activations.

  static constexpr int kProbeIterations = 2;
  static constexpr double kCertifyTolerance = 1e-9;  // relative stationarity residuals certify() accepts
  static constexpr double kGuessBalance = 1e-6;      // see guess_is_consistent()

  // identify() applies: two levels, the last one with at least n equalities
  // (its other rows, one- or two-sided, enter F weighted like the equalities).
  bool identification_applies() const {
    if (num_levels != 2 || n == 0 || rows_a[0] + rows_b[0] == 0) return false;
    int q1 = 0;
    for (int gi = offset[1]; gi < offset[2]; ++gi) q1 += state[gi] != kFree && lo[gi] == hi[gi];
    return q1 >= n;
  }

  // Ro, co: the equalities of the last level (at least n: identification_applies())
  // reduced by a QR, ||A_E x - b_E||^2 = ||Ro x - co||^2 + const. ro_ready
  // when they are the whole level (run_level then reuses the reduction).
  void reduce_last_level() {
    const int k = num_levels - 1;
    int q0 = 0;
    bool all = true;
    for (int gi = offset[k]; gi < offset[k + 1]; ++gi) {
      if (state[gi] == kFree) continue;
      if (lo[gi] == hi[gi]) ++q0;
      else all = false;
    }
    reduce_equalities(k, q0);
    Ro.block(0, 0, n, n) = SR.topLeftCorner(n, n).template triangularView<Eigen::Upper>();
    co.head(n) = cS.head(n);
    ro_ready = all;
  }

  // The q0 (>= n) equalities of level k, reduced by a Householder QR: R in the
  // upper triangle of SR's first n rows, Q^T b in cS (its first n entries
  // are c_1 of ||A x - b||^2 = ||R x - c_1||^2 + ||c_2||^2).
  void reduce_equalities(int k, int q0) {
    auto Sq = SR.block(0, 0, q0, n);
    int i = 0;
    for (int gi = offset[k]; gi < offset[k + 1]; ++gi) {
      if (state[gi] == kFree || lo[gi] != hi[gi]) continue;
      load_row(gi, tmp.data());
      Sq.row(i) = tmp.head(n).transpose();
      cS[i] = lo[gi];
      ++i;
    }
    detail::householder_qr(Sq, 0, 0.0, 0.0, false, tauS.head(n), permS.head(n), norm2.head(n), orig2.head(n),
                           work.data());
    detail::apply_qt(Sq, tauS.head(n), n, cS.head(q0), work.data());
  }

  // Residual of row gi at value v: v - bound when outside, else 0.
  double residual_at(int gi, double v) const {
    if (v > hi[gi]) return v - hi[gi];
    if (v < lo[gi]) return v - lo[gi];
    return 0.0;
  }

  bool identify(const ActiveSet* guess) {
    if (!identification_applies()) return false;
    reduce_last_level();
    // m1: the end of the rows F weighs (the objective's inequalities too, when it has some)
    const int m0 = offset[1];
    const int m1 = ro_ready ? m0 : offset[2];
    auto Rv = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>();
    // eps: the objective's curvature identification_weight times the
    // constraints' (mean squared row norms of each)
    double rows2 = 0.0;
    int nr = 0;
    for (int gi = 0; gi < m0; ++gi)
      if (state[gi] != kFree) {
        rows2 += rnorm[gi] * rnorm[gi];
        ++nr;
      }
    const double obj2 = Ro.block(0, 0, n, n).squaredNorm();
    if (nr == 0 || !(obj2 > 0.0)) return false;
    const double eps_final = settings.identification_weight * (rows2 / nr) / (obj2 / n);
    // Without a guess, a continuation: eps from 1e4 times its value down by
    // 100 per stage, each stage from the last one's minimizer (a strongly
    // weighted objective makes short, well-conditioned Newton steps; one
    // cold solve of the benchmark's MPC: 690 -> 490 us). With a guess, the
    // guess is a better start than any weighted stage (365 -> 393 us).
    double eps = guess == nullptr ? 1e4 * eps_final : eps_final;
    auto Hn = H.block(0, 0, n, n);
    auto set_h0 = [&] {
      H0.block(0, 0, n, n).noalias() = Ro.block(0, 0, n, n).transpose() * Rv;  // lower triangle used
      H0.block(0, 0, n, n) *= eps;
    };
    set_h0();
    const int max_newton = 30;
    int prev_changes = -1;
    bool force_rebuild = false;
    auto next_stage = [&] {
      if (eps <= eps_final) return false;
      eps = std::max(eps_final, eps * 1e-2);
      set_h0();
      force_rebuild = true;
      prev_changes = -1;
      return true;
    };
    level_product(0, x, ax);
    if (m1 > m0) level_product(1, x, ax);
    for (int it = 0; it < max_newton; ++it) {
      if (out_of_budget()) break;
      // generalized Hessian and gradient
      hr.head(n).noalias() = Rv * x.head(n);
      hr.head(n) -= co.head(n);
      hg.head(n).noalias() = Rv.transpose() * hr.head(n);
      hg.head(n) *= eps;
      // Hs = H0 + sum over S of a a^T: rebuilt every few iterations, else
      // updated by the rows that enter or leave S (lower triangle)
      auto Hsum = Hs.block(0, 0, n, n);
      const bool rebuild = it % 8 == 0 || force_rebuild;
      force_rebuild = false;
      if (rebuild) Hsum = H0.block(0, 0, n, n);
      int changes = 0;
      for (int gi = 0; gi < m1; ++gi) {
        const bool second = gi >= m0;  // the objective's inequalities, weighted by eps
        if (state[gi] == kFree || (second && lo[gi] == hi[gi])) continue;
        const double w = second ? eps : 1.0;
        double res = residual_at(gi, ax[gi]);
        std::int8_t s1 = lo[gi] == hi[gi] ? kEqual : res > 0.0 ? kUpper : res < 0.0 ? kLower : kInactive;
        if (it == 0 && s1 == kInactive) {
          // The first step is the guess's: its rows are held at their bound
          // (the Newton step of the guessed active set; the line search
          // then measures it on F itself).
          const Bound gb = second ? guessed(1, gi - m0, guess) : guessed(0, gi, guess);
          if (gb == Bound::Upper && std::isfinite(hi[gi])) {
            res = ax[gi] - hi[gi];
            s1 = kUpper;
          } else if (gb == Bound::Lower && std::isfinite(lo[gi])) {
            res = ax[gi] - lo[gi];
            s1 = kLower;
          }
        }
        const bool was_in = state[gi] != kInactive, in = s1 != kInactive;
        if (s1 != state[gi]) ++changes;
        state[gi] = s1;
        if (!in && (rebuild || !was_in)) continue;
        load_row(gi, tmp.data());
        if (rebuild ? in : in != was_in)
          Hsum.template selfadjointView<Eigen::Lower>().rankUpdate(tmp.head(n), in ? w : -w);
        if (in) hg.head(n) += (w * res) * tmp.head(n);
      }
      Hn.template triangularView<Eigen::Lower>() = Hsum;
      if (it > 0) result.info.activations += changes;  // S changes of the phase count as working-set changes
      if (it > 0 && changes == 0 && prev_changes >= 0) {  // the last full step kept S: x minimizes F
        if (next_stage()) { --it; continue; }
        break;
      }
      // Newton direction: H p = -g (Cholesky in place, lower triangle)
      if (!cholesky_in_place(Hn)) break;  // (not positive definite: a singular objective)
      hp.head(n) = -hg.head(n);
      Hn.template triangularView<Eigen::Lower>().solveInPlace(hp.head(n));
      Hn.template triangularView<Eigen::Lower>().transpose().solveInPlace(hp.head(n));
      if (!hp.head(n).allFinite()) break;
      if (it > 0 && changes == 0 && hp.head(n).norm() <= 1e-9 * (1.0 + x.head(n).norm())) {
        if (next_stage()) { --it; continue; }
        break;  // S kept and the Newton step is round-off: x minimizes F
      }
      ++result.info.iterations;
      // exact line search on phi(alpha) = F(x + alpha p)
      p.head(n) = hp.head(n);
      level_product(0, p, ap);
      if (m1 > m0) level_product(1, p, ap);
      hr.head(n).noalias() = Rv * p.head(n);  // Ro p
      const double c2 = eps * hr.head(n).squaredNorm();
      tmp.head(n).noalias() = Rv * x.head(n);
      tmp.head(n) -= co.head(n);
      const double c1 = eps * hr.head(n).dot(tmp.head(n));
      const double alpha = exact_line_search(m0, m1, eps, c1, c2);
      if (!(alpha > 0.0)) {
        if (it == 0) continue;  // the guess's step does not descend: Newton from x itself
        break;
      }
      x.head(n) += alpha * p.head(n);
      for (int gi = 0; gi < m1; ++gi) ax[gi] += alpha * ap[gi];
      prev_changes = std::abs(alpha - 1.0) <= 1e-9 ? changes : -1;
    }
    // the phase's active set, for the cascade: the rows violated at x
    // (within the capacity reserved by ensure_capacity: no allocation)
    for (int k = 0; k < 2; ++k) {
      id_guess.rows[k].resize(rows_a[k]);
      id_guess.bounds[k].resize(rows_b[k]);
      for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
        const int gi = offset[k] + r;
        Bound b = Bound::Inactive;
        if (state[gi] != kFree) {
          const double res = residual_at(gi, ax[gi]);
          if (lo[gi] == hi[gi]) b = Bound::Equality;
          else if (res > 0.0) b = Bound::Upper;
          else if (res < 0.0) b = Bound::Lower;
          state[gi] = kInactive;
        }
        if (r < rows_a[k]) id_guess.rows[k][r] = b;
        else id_guess.bounds[k][r - rows_a[k]] = b;
      }
    }
    return true;  // (a phase stopped early still hands over a better start: F decreased)
  }

  // ---- certification of a candidate active set (two-level problems) ----
  //
  // A candidate (the warm start's active set, or the identification phase's)
  // names the rows of level 1 held at a bound (V) and the rows of level 2
  // held. certify() computes the lexicographic optimum *of that set* in one
  // batch and accepts it only when the optimality conditions of both levels
  // hold, recomputed from the data at the point found:
  //   level 1: x1 minimizes ||A_V x - b_V||^2 (pivoted QR of A_V^T; the
  //     residual of dependent rows from the small system in the dependent
  //     unknowns); V splits into V+ (nonzero residual: violated, fixed at
  //     its value) and V0 (zero residual: at its bound);
  //   level 2: x = x1 + Z y, Z the null space of A_V, y the minimum-norm
  //     least-squares solution of the level's held rows;
  //   checks: every other row of level 1 within its bounds; every V+ row
  //     violated on the side it is held; sum_r a_r v_r = 0 over the rows
  //     violated at x (x minimizes level 1: dist^2 is C1 and convex); the
  //     level-2 gradient g = -A_V^T mu with mu of the right sign on V0
  //     (x minimizes level 2 over level 1's minimizers, which are the x with
  //     A_V+ x fixed and the other rows within their bounds: the violations
  //     of a least-squares level are the same at all its minimizers); level
  //     2's held rows outside or at their bound on the held side, its other
  //     rows inside.
  // These are the KKT conditions of a convex problem: sufficient. A
  // candidate that fails any of them is left to the cascade, which is exact
  // from any start (a failed certification costs one factorization). When
  // several multiplier vectors exist (dependent rows), only the basic one is
  // tried; a wrong sign there also goes to the cascade.
  // Whether the warm start's x looks like the answer of its active set, the
  // test that a certification of the guess is worth its factorization: on
  // level 1, every guessed row at or beyond its bound, every other row within
  // its bounds, and the violations balanced (sum_r a_r v_r = 0: x minimizes
  // the level's least squares). A problem's own answer passes; a crowd
  // period's shifted guess violates the rows of the sample that entered the
  // horizon, and a walk's shifted guess violates two or three guessed rows
  // slightly without balance (both would fail certification, at 35 us).
  bool guess_is_consistent(const ActiveSet& guess) {
    level_product(0, x, ax);
    g.head(n).setZero();
    double scale = 0.0;
    for (int gi = offset[0]; gi < offset[1]; ++gi) {
      if (state[gi] == kFree) continue;
      const Bound gb = lo[gi] == hi[gi] ? Bound::Equality : guessed(0, gi - offset[0], &guess);
      const double v = residual_at(gi, ax[gi]);
      if (gb == Bound::Inactive) {
        if (std::abs(v) > tol[gi]) return false;
        continue;
      }
      if (gb == Bound::Upper && ax[gi] < hi[gi] - tol[gi]) return false;
      if (gb == Bound::Lower && ax[gi] > lo[gi] + tol[gi]) return false;
      if (std::abs(v) <= tol[gi]) continue;
      load_row(gi, tmp.data());
      g.head(n) += v * tmp.head(n);
      scale += std::abs(v) * rnorm[gi];
    }
    return g.head(n).lpNorm<Eigen::Infinity>() <= kGuessBalance * (1.0 + scale);
  }

  bool certify(const ActiveSet& cand) {
    if (n == 0 || num_levels != 2) return false;
    if (certify_set(cand)) return true;
    for (int gi = offset[0]; gi < offset[2]; ++gi)
      if (state[gi] != kFree) state[gi] = kInactive;  // as prepare() left them
    return false;
  }

  // States of level k's rows as the candidate holds them (equalities always;
  // a guessed bound only where it is finite); their indices into out, in row
  // order. Returns how many.
  int hold_candidate(int k, const ActiveSet& cand, std::vector<int>& out) {
    int m = 0;
    for (int gi = offset[k]; gi < offset[k + 1]; ++gi) {
      if (state[gi] == kFree) continue;
      std::int8_t s = kInactive;
      if (lo[gi] == hi[gi]) {
        s = kEqual;
      } else {
        const Bound gb = guessed(k, gi - offset[k], &cand);
        if (gb == Bound::Upper && std::isfinite(hi[gi])) s = kUpper;
        else if (gb == Bound::Lower && std::isfinite(lo[gi])) s = kLower;
      }
      state[gi] = s;
      if (s != kInactive) out[m++] = gi;
    }
    return m;
  }

  bool certify_set(const ActiveSet& cand) {
    const int b0 = offset[0], e0 = offset[1], b1 = offset[1], e1 = offset[2];
    // V, the held rows of level 1, in row order (widx)
    const int m = hold_candidate(0, cand, widx);
    if (m == 0) return false;  // a feasible level with nothing held: the cascade costs nothing there
    auto Cv = C.block(0, 0, n, m);
    for (int j = 0; j < m; ++j) load_row(widx[j], Cv.col(j).data());
    const int r1 = detail::householder_qr(Cv, 0, settings.rank_tolerance, 0.0, true, tauC.head(m), permC.head(m),
                                          norm2.head(m), orig2.head(m), work.data());
    const int nd = m - r1;  // dependent rows
    if (r1 == 0 || nd > n) return false;
    // bb = P^T b; residuals of the least squares: u = bb1 - K s, (I + K^T K) s = K^T bb1 - bb2,
    // K = R11^-1 R12; the residual of pivoted row i is -(K s)_i (i < r1) or s_(i - r1)
    for (int i = 0; i < m; ++i) {
      const int gi = widx[permC[i]];
      t[i] = state[gi] == kUpper ? hi[gi] : lo[gi];
    }
    auto u = y.head(r1);
    u = t.head(r1);
    resS.head(m).setZero();
    if (nd > 0) {
      auto K = B.block(0, 0, r1, nd);
      K = Cv.block(0, r1, r1, nd);
      Cv.topLeftCorner(r1, r1).template triangularView<Eigen::Upper>().solveInPlace(K);
      auto Hd = Hs.block(0, 0, nd, nd);
      Hd.template triangularView<Eigen::Lower>() = K.transpose() * K;
      Hd.diagonal().array() += 1.0;
      auto sv = resS.segment(r1, nd);
      sv.noalias() = K.transpose() * t.head(r1);
      sv -= t.segment(r1, nd);
      if (!cholesky_in_place(Hd)) return false;
      Hd.template triangularView<Eigen::Lower>().solveInPlace(sv);
      Hd.template triangularView<Eigen::Lower>().transpose().solveInPlace(sv);
      resS.head(r1).noalias() = -(K * sv);
      u += resS.head(r1);
    }
    // x1 = Q [R11^-T u; 0]
    auto x1 = ppart.head(n);
    x1.setZero();
    x1.head(r1) = u;
    detail::solve_rt(Cv, r1, x1.data());
    detail::apply_q(Cv, tauC.head(r1), r1, x1, work.data());
    // V+ / V0, and the sign of every violated row
    for (int i = 0; i < m; ++i) {
      const int gi = widx[permC[i]];
      const double v = resS[i];
      if (std::abs(v) <= tol[gi]) continue;  // V0
      // (the check at the point below would see it too: an early exit)
      if ((state[gi] == kUpper && v < 0.0) || (state[gi] == kLower && v > 0.0)) return false;
    }
    // level 2: the held rows (equalities; inequalities the candidate holds)
    const int q2 = hold_candidate(1, cand, sidx);
    const int d = n - r1;
    auto xs = p.head(n);
    xs = x1;
    const bool use_ro = ro_ready;
    if (d > 0 && q2 > 0) {
      auto Zd = Z.block(0, 0, n, d);
      detail::form_null_basis(Cv, tauC.head(r1), r1, Zd, work.data());
      int qm = 0;
      if (use_ro) {
        qm = n;
        M.block(0, 0, n, d).noalias() = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * Zd;
        t.head(n) = co.head(n);
        t.head(n).noalias() -= Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * x1;
      } else {
        qm = q2;
        for (int i = 0; i < q2; ++i) {
          load_row(sidx[i], tmp.data());
          M.row(i).head(d).noalias() = tmp.head(n).transpose() * Zd;
          t[i] = (state[sidx[i]] == kUpper ? hi[sidx[i]] : lo[sidx[i]]) - tmp.head(n).dot(x1);
        }
      }
      cod_solve(qm, d, 0.0);
      xs.noalias() += Zd * delta.head(d);
    }
    if (!xs.allFinite()) return false;
    // checks at xs, from the data
    level_product(0, xs, ax);
    level_product(1, xs, ax);
    g.head(n).setZero();  // level 1's gradient, sum over its violated rows of a_r v_r
    double g1scale = 0.0;
    for (int gi = b0; gi < e0; ++gi) {
      if (state[gi] == kFree) continue;
      const double v = residual_at(gi, ax[gi]);
      if (state[gi] == kInactive) {
        if (std::abs(v) > tol[gi]) return false;
        continue;
      }
      const double dv = ax[gi] - bound_of(gi);  // the residual as held
      if (std::abs(dv) <= tol[gi]) continue;     // at its bound
      if (state[gi] != kEqual && std::abs(v - dv) > tol[gi]) return false;  // held on the wrong side
      load_row(gi, tmp.data());
      g.head(n) += dv * tmp.head(n);
      g1scale += std::abs(dv) * rnorm[gi];
    }
    if (!(g.head(n).lpNorm<Eigen::Infinity>() <= kCertifyTolerance * (1.0 + g1scale))) return false;
    // level 2's rows, and its gradient
    hg.head(n).setZero();
    for (int gi = b1; gi < e1; ++gi) {
      if (state[gi] == kFree) continue;
      const double v = residual_at(gi, ax[gi]);
      if (state[gi] == kInactive) {
        if (std::abs(v) > tol[gi]) return false;
        continue;
      }
      const double dv = ax[gi] - bound_of(gi);
      if (state[gi] == kUpper && dv < -tol[gi]) return false;  // inside: not a term
      if (state[gi] == kLower && dv > tol[gi]) return false;
      if (use_ro && state[gi] == kEqual) continue;  // in Ro below
      load_row(gi, tmp.data());
      hg.head(n) += dv * tmp.head(n);
    }
    if (use_ro) {
      hr.head(n).noalias() = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * xs;
      hr.head(n) -= co.head(n);
      hg.head(n).noalias() += Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>().transpose() * hr.head(n);
    }
    // multipliers: A_V^T mu = -g2, basic solution (dependent rows 0)
    auto c = hp.head(n);
    c = -hg.head(n);
    detail::apply_qt(Cv, tauC.head(r1), r1, c, work.data());
    detail::solve_r(Cv, r1, c.data());
    const double gscale = 1.0 + hg.head(n).lpNorm<Eigen::Infinity>();
    double mscale = 0.0;
    hr.head(n) = hg.head(n);  // the stationarity residual g2 + A_V^T mu
    for (int i = 0; i < r1; ++i) {
      const int gi = widx[permC[i]];
      load_row(gi, tmp.data());
      hr.head(n) += c[i] * tmp.head(n);
      mscale = std::max(mscale, std::abs(c[i]) * rnorm[gi]);
      if (std::abs(ax[gi] - bound_of(gi)) > tol[gi] || state[gi] == kEqual) continue;  // V+: a free multiplier
      const double mu = c[i] * rnorm[gi] / gscale;
      if ((state[gi] == kUpper ? -mu : mu) > settings.dual_tolerance) return false;
    }
    if (!(hr.head(n).lpNorm<Eigen::Infinity>() <= kCertifyTolerance * (gscale + mscale))) return false;
    // certified: the states a finished cascade leaves
    x.head(n) = xs;
    for (int gi = b0; gi < e0; ++gi) {
      const std::int8_t s = state[gi];
      if (s == kFree || s == kInactive) continue;
      held[gi] = static_cast<std::int8_t>(s == kLower ? Bound::Lower : s == kUpper ? Bound::Upper : Bound::Equality);
      if (s == kEqual || std::abs(ax[gi] - bound_of(gi)) > tol[gi]) {
        state[gi] = kFixed;
        fixed[gi] = ax[gi];
      }
    }
    for (int gi = b1; gi < e1; ++gi) {
      const std::int8_t s = state[gi];
      if (s == kLower || s == kUpper || s == kEqual)
        held[gi] = static_cast<std::int8_t>(s == kLower ? Bound::Lower : s == kUpper ? Bound::Upper : Bound::Equality);
    }
    ++result.info.iterations;
    return true;
  }

  // In place: the lower triangle of H becomes its Cholesky factor L (H = L L^T),
  // column by column (left-looking, one matrix-vector product per column).
  static bool cholesky_in_place(Eigen::Ref<Eigen::MatrixXd> Hm) {
    const int m = static_cast<int>(Hm.rows());
    for (int j = 0; j < m; ++j) {
      if (j > 0) Hm.col(j).tail(m - j).noalias() -= Hm.block(j, 0, m - j, j) * Hm.row(j).head(j).transpose();
      const double d = Hm(j, j);
      if (!(d > 0.0)) return false;
      const double sd = std::sqrt(d);
      Hm.col(j).tail(m - j) /= sd;
    }
    return true;
  }

  // The minimizer of phi(alpha) = 1/2 sum_r dist(ax_r + alpha ap_r)^2 + c1 alpha + c2 alpha^2 / 2
  // over alpha > 0 (phi' nondecreasing and piecewise linear): Newton steps on
  // phi' inside the piece at hand, safeguarded by a bracket.
  double exact_line_search(int m0, int m1, double w1, double c1, double c2) {
    // the rows that move, and their breakpoints (NaN: none on that side);
    // rows m0..m1 (the objective's inequalities) weigh w1
    const double nan = std::numeric_limits<double>::quiet_NaN();
    int cnt = 0;
    for (int gi = 0; gi < m1; ++gi) {
      if (state[gi] == kFree || ap[gi] == 0.0 || (gi >= m0 && lo[gi] == hi[gi])) continue;
      const double inv = 1.0 / ap[gi];
      widx[cnt] = gi;
      lsu[cnt] = hi[gi] != kInfinity ? (hi[gi] - ax[gi]) * inv : nan;
      lsl[cnt] = lo[gi] != -kInfinity && lo[gi] != hi[gi] ? (lo[gi] - ax[gi]) * inv : nan;
      ++cnt;
    }
    auto eval = [&](double alpha, double& dphi, double& sl, double& sr, double& bl, double& bh) {
      dphi = c1 + c2 * alpha;
      sl = sr = c2;
      bl = 0.0;
      bh = kInfinity;
      for (int j = 0; j < cnt; ++j) {
        const int gi = widx[j];
        const double a = ap[gi], w = gi < m0 ? 1.0 : w1, wa2 = w * a * a;
        const double v = ax[gi] + alpha * a;
        const double u = hi[gi], l = lo[gi];
        if (v > u || v < l) {
          dphi += w * a * (v > u ? v - u : v - l);
          sl += wa2;
          sr += wa2;
        } else {
          if ((v == u && a > 0.0) || (v == l && a < 0.0)) sr += wa2;
          if ((v == u && a < 0.0) || (v == l && a > 0.0)) sl += wa2;
        }
        const double b1 = lsu[j], b2 = lsl[j];
        if (b1 > alpha) bh = std::min(bh, b1);
        else if (b1 < alpha) bl = std::max(bl, b1);
        if (b2 > alpha) bh = std::min(bh, b2);
        else if (b2 < alpha) bl = std::max(bl, b2);
      }
    };
    double dphi, sl, sr, bl, bh;
    eval(0.0, dphi, sl, sr, bl, bh);
    if (!(dphi < 0.0)) return 0.0;
    const double eps = 1e-13 * std::abs(dphi);
    double a_lo = 0.0, a_hi = kInfinity, alpha = 1.0;
    for (int it = 0; it < 64; ++it) {
      eval(alpha, dphi, sl, sr, bl, bh);
      if (std::abs(dphi) <= eps) return alpha;
      if (dphi > 0.0) a_hi = alpha;
      else a_lo = alpha;
      double c;
      if (dphi < 0.0) {
        c = sr > 0.0 ? alpha - dphi / sr : bh;
        if (sr > 0.0 && c <= bh) return c;
      } else {
        c = sl > 0.0 ? alpha - dphi / sl : bl;
        if (sl > 0.0 && c >= bl) return c;
      }
      if (!(c > a_lo && c < a_hi)) c = a_hi == kInfinity ? 2.0 * std::max(alpha, 1.0) : 0.5 * (a_lo + a_hi);
      if (!std::isfinite(c)) break;
      alpha = c;
    }
    return a_lo;
  }

  // Primal active-set iterations for level k. Returns false when stopped.
  bool run_level(int k) {
    const int first_k = offset[k], end_k = offset[k + 1];
    const double rank_tol = settings.rank_tolerance;
    // A level whose S is all equalities (e.g. the objective level) keeps S
    // for good: its q rows are reduced once to R (n x n) and c = Q^T b, since
    // ||A_S x - b||^2 = ||R x - c_1||^2 + ||c_2||^2; every iteration then
    // works on n rows instead of q.
    bool reduced = false;
    {
      int q0 = 0;
      bool all_equal = true;
      for (int gi = first_k; gi < end_k; ++gi) {
        if (state[gi] == kFree) continue;
        if (state[gi] != kEqual) all_equal = false;
        ++q0;
      }
      if (all_equal && ro_ready && k == num_levels - 1) {
        AST.block(0, 0, n, n) = Ro.block(0, 0, n, n).transpose();
        cS.head(n) = co.head(n);
        reduced = true;
      } else if (all_equal && q0 > n && n > 0) {
        reduce_equalities(k, q0);  // every non-free row of the level is an equality (kEqual: lo == hi)
        AST.block(0, 0, n, n) = SR.topLeftCorner(n, n).template triangularView<Eigen::Upper>().transpose();
        reduced = true;
      }
    }
    if (!adopt_s_as_w(first_k)) w_sync(first_k);
    // Anti-cycling: after a run of zero-length steps (a degenerate vertex),
    // the smallest-index rule (Bland) chooses the row that leaves W.
    int zero_steps = 0;
    while (true) {
      if (out_of_budget()) return false;
      ++result.info.iterations;
      s_current = false;

      // ---- working set of earlier levels (the updated QR of W) ----
      int q = 0;
      for (int gi = first_k; gi < end_k; ++gi)
        if (state[gi] == kLower || state[gi] == kUpper || state[gi] == kEqual) sidx[q++] = gi;
      const int rank = wqr.size();
      // Particular step: R^T u = (target - a x) of the columns, ppart = Q [u; 0].
      for (int j = 0; j < rank; ++j) {
        const int gj = wqr.id(j);
        // A row within its tolerance of the target is not snapped: with a
        // nearly dependent working set, snapping round-off would be a huge step.
        y[j] = bound_of(gj) - ax[gj];
        if (std::abs(y[j]) <= tol[gj]) y[j] = 0.0;
      }
      detail::solve_rt(wqr.R(), rank, y.data());
      if (rank > 0)
        ppart.head(n).noalias() = wqr.Q().leftCols(rank) * y.head(rank);
      else
        ppart.head(n).setZero();

      // ---- least-squares step of S in the null space ----
      const int d = n - rank;
      const auto Zd = wqr.Q().rightCols(d);
      const int qm = reduced ? n : q;  // rows of the least-squares system
      auto ASt = AST.block(0, 0, n, qm);
      if (!reduced)
        for (int i = 0; i < q; ++i) load_row(sidx[i], ASt.col(i).data());
      p.head(n) = ppart.head(n);
      if (q > 0 && d > 0) {
        auto Md = M.block(0, 0, qm, d);
        if (rank > 0)
          Md.noalias() = ASt.transpose() * Zd;
        else
          Md = ASt.transpose();
        if (reduced) {
          tmp.head(n) = x.head(n) + ppart.head(n);
          t.head(n) = cS.head(n);
          t.head(n).noalias() -= ASt.transpose() * tmp.head(n);
        } else {
          for (int i = 0; i < q; ++i) t[i] = bound_of(sidx[i]) - ax[sidx[i]];
          t.head(q).noalias() -= ASt.transpose() * ppart.head(n);
        }
        // Rank threshold on the scale of the rows of S (not of A_S Z, which is
        // round-off when S lies in the span of W).
        double mmax = 0.0;
        for (int i = 0; i < q; ++i) mmax = std::max(mmax, rnorm[sidx[i]]);
        if (rank == 0 && !reduced && s_solve(k, q)) {
          p.head(n) += delta.head(n);
          s_current = true;
          goto step_done;
        }
        cod_solve(qm, d, rank_tol * mmax);
        if (rank > 0)
          p.head(n).noalias() += Zd * delta.head(d);
        else
          p.head(n) += delta.head(d);
      }
    step_done:
      if (!p.head(n).allFinite()) {
        status = Status::NumericalError;
        return false;
      }

      // ---- ratio test over the rows of levels <= k that are not held ----
      const double pnorm = p.head(n).norm();
      double alpha = 1.0;
      int block = -1;
      std::int8_t block_side = kInactive;
      if (pnorm > 0.0) {
        for (int j = 0; j <= k; ++j) level_product(j, p, ap);
        for (int gi = 0; gi < end_k; ++gi) {
          if (state[gi] != kInactive) continue;
          const double a = ap[gi];
          if (std::abs(a) <= 1e-13 * rnorm[gi] * pnorm) continue;
          double step;
          std::int8_t side;
          if (a > 0.0) {
            if (hi[gi] == kInfinity) continue;
            step = std::max(0.0, hi[gi] - ax[gi]) / a;
            side = kUpper;
          } else {
            if (lo[gi] == -kInfinity) continue;
            step = std::max(0.0, ax[gi] - lo[gi]) / (-a);
            side = kLower;
          }
          if (step >= alpha) continue;
          if (gi < first_k) {
            // A held row must be independent of W (else it cannot block).
            if (d == 0) continue;
            load_row(gi, tmp.data());
            const double proj = rank > 0 ? (Zd.transpose() * tmp.head(n)).norm() : tmp.head(n).norm();
            if (proj <= rank_tol * rnorm[gi] * 10.0) continue;
          }
          alpha = step;
          block = gi;
          block_side = side;
        }
      }
      x.head(n) += alpha * p.head(n);
      if (pnorm > 0.0)
        for (int gi = 0; gi < end_k; ++gi)
          if (state[gi] != kFree) ax[gi] += alpha * ap[gi];
      zero_steps = alpha * pnorm == 0.0 ? zero_steps + 1 : 0;
      if (block >= 0) {
        state[block] = block_side;
        held[block] = static_cast<std::int8_t>(block_side == kLower ? Bound::Lower : Bound::Upper);
        ++result.info.activations;
        if (block < first_k && !w_insert(block, wqr.size(), false)) state[block] = kInactive;  // (independent by the test above)
        continue;
      }

      // ---- full step: multiplier test ----
      bool removed = false;
      for (int i = 0; i < q; ++i) {
        const int gi = sidx[i];
        const double res = ax[gi] - bound_of(gi);
        if ((state[gi] == kUpper && res < -tol[gi]) || (state[gi] == kLower && res > tol[gi])) {
          // Its multiplier (the residual) points inside: release it, or hold
          // it at the other bound when the step took it across the interval.
          ++result.info.deactivations;
          removed = true;
          if (state[gi] == kUpper && ax[gi] < lo[gi] - tol[gi]) {
            state[gi] = kLower;
            held[gi] = static_cast<std::int8_t>(Bound::Lower);
            ++result.info.activations;
          } else if (state[gi] == kLower && ax[gi] > hi[gi] + tol[gi]) {
            state[gi] = kUpper;
            held[gi] = static_cast<std::int8_t>(Bound::Upper);
            ++result.info.activations;
          } else {
            state[gi] = kInactive;
          }
        }
      }
      if (removed) continue;
      if (rank > wf && q > 0) {
        if (reduced) {
          resS.head(n) = -cS.head(n);
          resS.head(n).noalias() += ASt.transpose() * x.head(n);
        } else {
          for (int i = 0; i < q; ++i) resS[i] = ax[sidx[i]] - bound_of(sidx[i]);
        }
        g.head(n).noalias() = ASt * resS.head(qm);
        const double gscale = 1.0 + g.head(n).lpNorm<Eigen::Infinity>();
        y.head(rank).noalias() = -(wqr.Q().leftCols(rank).transpose() * g.head(n));
        detail::solve_r(wqr.R(), rank, y.data());
        int worst = -1;
        double worst_val = settings.dual_tolerance;
        for (int j = wf; j < rank; ++j) {
          const int gi = wqr.id(j);
          const double mu = y[j] * rnorm[gi] / gscale;
          const double wrong = state[gi] == kUpper ? -mu : mu;
          if (wrong > settings.dual_tolerance && zero_steps > 4 && (worst < 0 || gi < worst)) {
            worst = gi;
          } else if (wrong > worst_val && zero_steps <= 4) {
            worst_val = wrong;
            worst = gi;
          }
        }
        if (worst >= 0) {
          state[worst] = kInactive;
          w_delete(wqr.position(worst));
          ++result.info.deactivations;
          continue;
        }
      }
      return true;
    }
  }

  void write_active_set() {
    const int P = static_cast<int>(problem->levels.size());
    ActiveSet& as = result.active_set;
    as.rows.resize(P);
    as.bounds.resize(P);
    for (int k = 0; k < P; ++k) {
      as.rows[k].resize(rows_a[k]);
      as.bounds[k].resize(rows_b[k]);
      for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
        const int gi = offset[k] + r;
        Bound b = Bound::Inactive;
        switch (state[gi]) {
          case kLower: b = Bound::Lower; break;
          case kUpper: b = Bound::Upper; break;
          case kEqual: b = Bound::Equality; break;
          case kFixed: b = static_cast<Bound>(held[gi]); break;
          default: break;
        }
        if (r < rows_a[k]) as.rows[k][r] = b;
        else as.bounds[k][r - rows_a[k]] = b;
      }
    }
  }

  const Result& solve(const Problem& pb, const WarmStart& ws) {
    t_start = Clock::now();
    Info& info = result.info;
    info.status = Status::NotRun;
    info.iterations = info.activations = info.deactivations = info.active_set_changes = 0;
    info.setup_time_s = info.solve_time_s = 0.0;
    info.message.clear();
    status = Status::Solved;

    std::string msg = check_problem(pb);
    if (!msg.empty()) {
      info.status = Status::InvalidInput;
      info.message = std::move(msg);
      result.x = Eigen::VectorXd::Zero(std::max(pb.num_variables, 0));
      result.violation.clear();
      result.bound_violation.clear();
      result.squared_norm.clear();
      result.active_set.rows.clear();
      result.active_set.bounds.clear();
      info.setup_time_s = seconds_since(t_start);
      return result;
    }
    prepare(pb);
    if (ws.x != nullptr && ws.x->size() == n && ws.x->allFinite())
      x.head(n) = *ws.x;
    else
      x.head(n).setZero();
    const auto t_setup = Clock::now();
    info.setup_time_s = std::chrono::duration<double>(t_setup - t_start).count();

    // Two-level problems: the identification phase (identify()). A warm
    // start first gets a short probe: the cascade's first level from the
    // guess, a few iterations; when it finishes, the guess was good and the
    // cascade goes on from there (the phase would only add its own
    // iterations: a walk without people needs some 5 changes from the
    // shifted guess); when it does not, the problem restarts with the phase.
    ro_ready = false;
    probe_limit = std::numeric_limits<int>::max();
    probe_exhausted = false;
    bool identified = false;
    int k0 = 0;
    // Two-level problems first try to certify the guess (certify()): a
    // right guess costs one batch factorization instead of the cascade's.
    bool certified = false;
    if (ws.active_set != nullptr && identification_applies() && guess_is_consistent(*ws.active_set))
      certified = certify(*ws.active_set);
    if (certified) {
      k0 = num_levels;
    } else if (settings.identification_weight > 0.0 && identification_applies()) {
      if (ws.active_set != nullptr && ws.x != nullptr) {
        probe_limit = result.info.iterations + kProbeIterations;
        const bool done = !start_level(0, ws.active_set) || run_level(0);
        probe_limit = std::numeric_limits<int>::max();
        if (done) {
          finish_level(0);
          k0 = 1;
        } else if (probe_exhausted) {
          prepare(pb, true);  // the counters of info are kept, and the probe's QR of S serves again
          if (ws.x->size() == n && ws.x->allFinite()) x.head(n) = *ws.x;
          else x.head(n).setZero();
        }
      }
      if (k0 == 0 && status == Status::Solved) identified = identify(ws.active_set);
      // the phase's point names the set the cascade would verify: certify it at once
      if (identified && status == Status::Solved && certify(id_guess)) k0 = num_levels;
    }
    for (int k = k0; k < num_levels && status == Status::Solved; ++k) {
      if (start_level(k, identified ? &id_guess : ws.active_set) && !run_level(k)) break;
      finish_level(k);
    }
    result.x.resize(n);
    result.x = x.head(n);
    evaluate(pb, result.x, result);
    write_active_set();
    info.status = status;
    info.active_set_changes = info.activations + info.deactivations;
    info.solve_time_s = seconds_since(t_setup);
    return result;
  }
};

LexLsSolver::LexLsSolver(const Settings& settings) : impl_(nullptr) {
  const std::string e = settings.validate();
  if (!e.empty()) throw std::invalid_argument("safewalk::solver::Settings: " + e);
  impl_ = new Impl;
  impl_->settings = settings;
}

LexLsSolver::~LexLsSolver() { delete impl_; }

LexLsSolver::LexLsSolver(LexLsSolver&& other) noexcept : impl_(other.impl_) { other.impl_ = nullptr; }

LexLsSolver& LexLsSolver::operator=(LexLsSolver&& other) noexcept {
  if (this != &other) {
    delete impl_;
    impl_ = other.impl_;
    other.impl_ = nullptr;
  }
  return *this;
}

void LexLsSolver::reserve(int num_variables, const std::vector<int>& rows_per_level) {
  int total = 0, max_level = 0;
  for (int r : rows_per_level) {
    total += r;
    max_level = std::max(max_level, r);
  }
  if (impl_->settings.regularization > 0.0) {
    total += num_variables;
    max_level = std::max(max_level, num_variables);
  }
  impl_->ensure_capacity(num_variables, total, max_level);
}

const Result& LexLsSolver::solve(const Problem& problem, const WarmStart& warm_start) {
  return impl_->solve(problem, warm_start);
}

const Settings& LexLsSolver::settings() const { return impl_->settings; }
const Result& LexLsSolver::result() const { return impl_->result; }

}  // namespace safewalk::solver
