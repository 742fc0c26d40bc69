// One level of the cascade: its initial S (start_level), its primal
// active-set iterations (run_level) and what it leaves to the later levels
// (finish_level). Each iteration: the particular step onto W's targets, the
// minimum-norm least-squares step of S in the null space of W, the ratio
// test over the rows not held, then (on a full step) the multiplier tests of
// S and of W.
#include "lexls_impl.hpp"

#include "dense_qr.hpp"

#include <algorithm>

namespace safewalk::solver {

// Initial S of level k: equalities, rows violated at x, rows guessed active
// that are at their bound at x (a guessed row strictly inside is left to
// the ratio test: pulling it to its bound would be an artificial target).
// Returns true when some S row has a nonzero residual (the level needs work).
bool LexLsSolver::Impl::start_level(int k, const ActiveSet* guess) {
  level_product(k, x, ax);
  bool work_needed = false;
  for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
    const int gi = offset[k] + r;
    if (state[gi] == RowState::Free) continue;
    const RowState s = start_state(k, r, guess);
    state[gi] = s;
    if (s != RowState::Inactive) {
      held[gi] = detail::bound_of_state(s);
      if (std::abs(ax[gi] - bound_of(gi)) > tol[gi]) work_needed = true;
    }
  }
  return work_needed;
}

// The initial state of row r of level k at x (a violated row the guess did
// not hold counts as an activation).
RowState LexLsSolver::Impl::start_state(int k, int r, const ActiveSet* guess) {
  const int gi = offset[k] + r;
  const Bound gb = guessed(k, r, guess);
  const Bound b = start_bound(ax[gi], lo[gi], hi[gi], tol[gi], gb);
  switch (b) {
    case Bound::Equality: return RowState::Equal;
    case Bound::Inactive: return RowState::Inactive;
    case Bound::Upper:
    case Bound::Lower:
      if (b != gb) ++result.info.activations;  // held only because it is violated
      return b == Bound::Upper ? RowState::Upper : RowState::Lower;
  }
  return RowState::Inactive;
}

// Level k done: rows with a nonzero optimal violation (and equalities) are
// fixed at their value; rows held at a bound with zero violation stay in W.
void LexLsSolver::Impl::finish_level(int k) {
  level_product(k, x, ax);
  for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) fix_if_off_bound(offset[k] + r);
}

// A level whose S is all equalities (e.g. the objective level) keeps S for
// good: its q rows are reduced once to R (n x n) and c = Q^T b, since
// ||A_S x - b||^2 = ||R x - c_1||^2 + ||c_2||^2; every iteration then works
// on n rows instead of q. Returns whether level k is reduced (R^T in AST, c in cS).
bool LexLsSolver::Impl::reduce_level_objective(int k) {
  int q0 = 0;
  bool all_equal = true;
  for (int gi = offset[k]; gi < offset[k + 1]; ++gi) {
    if (state[gi] == RowState::Free) continue;
    if (state[gi] != RowState::Equal) all_equal = false;
    ++q0;
  }
  if (all_equal && ro_ready && k == num_levels - 1) {
    AST.block(0, 0, n, n) = Ro.block(0, 0, n, n).transpose();
    cS.head(n) = co.head(n);
    return true;
  }
  if (all_equal && q0 > n && n > 0) {
    reduce_equalities(k, q0);  // every non-free row of the level is an equality (Equal: lo == hi)
    AST.block(0, 0, n, n) = SR.topLeftCorner(n, n).template triangularView<Eigen::Upper>().transpose();
    return true;
  }
  return false;
}

// Primal active-set iterations for level k. Returns false when stopped.
// Anti-cycling: after a run of zero-length steps (a degenerate vertex), the
// smallest-index rule (Bland) chooses the row that leaves W.
bool LexLsSolver::Impl::run_level(int k) {
  const int first_k = offset[k], end_k = offset[k + 1];
  const bool reduced = reduce_level_objective(k);
  if (!adopt_s_as_w(first_k)) w_sync(first_k);
  int zero_steps = 0;
  while (true) {
    if (out_of_budget()) return false;
    ++result.info.iterations;
    ++result.info.level_iterations;
    s_current = false;
    const int q = collect_s(first_k, end_k);
    const int rank = wqr.size();
    particular_step(rank);
    least_squares_step(k, q, rank, reduced);
    if (!p.head(n).allFinite()) {
      status = Status::NumericalError;
      return false;
    }
    const double pnorm = p.head(n).norm();
    const Blocking b = ratio_test(k, rank, pnorm);
    take_step(end_k, b.alpha, pnorm);
    zero_steps = b.alpha * pnorm == 0.0 ? zero_steps + 1 : 0;
    if (b.row >= 0) {
      activate_blocking(b, first_k);
      continue;
    }
    if (release_s_rows(q)) continue;
    if (release_w_row(q, rank, reduced, zero_steps)) continue;
    if (settings.compute_residuals) store_multipliers(k, q, rank, reduced);
    return true;
  }
}

// The rows of S (level k's held rows) into sidx, in row order; returns q.
int LexLsSolver::Impl::collect_s(int first_k, int end_k) {
  int q = 0;
  for (int gi = first_k; gi < end_k; ++gi)
    if (state[gi] == RowState::Lower || state[gi] == RowState::Upper || state[gi] == RowState::Equal) sidx[q++] = gi;
  return q;
}

// Particular step onto W's targets: R^T u = (target - a x) of the columns,
// ppart = Q [u; 0].
void LexLsSolver::Impl::particular_step(int rank) {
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
}

// p = ppart + the minimum-norm least-squares step of S's q rows in the null
// space Z of W (d = n - rank columns): the fast path of a level without W
// (s_solve), else the complete orthogonal decomposition of A_S Z. Loads the
// rows of S into AST (unless the level is reduced).
void LexLsSolver::Impl::least_squares_step(int k, int q, int rank, bool reduced) {
  const int d = n - rank;
  const auto Zd = wqr.Q().rightCols(d);
  const int qm = reduced ? n : q;  // rows of the least-squares system
  auto ASt = AST.block(0, 0, n, qm);
  if (!reduced)
    for (int i = 0; i < q; ++i) load_row(sidx[i], ASt.col(i).data());
  p.head(n) = ppart.head(n);
  if (q == 0 || d == 0) return;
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
  if (rank == 0 && !reduced && s_solve(k, q)) {
    p.head(n) += delta.head(n);
    s_current = true;
    return;
  }
  // Rank threshold on the scale of the rows of S (not of A_S Z, which is
  // round-off when S lies in the span of W).
  double mmax = 0.0;
  for (int i = 0; i < q; ++i) mmax = std::max(mmax, rnorm[sidx[i]]);
  cod_solve(qm, d, settings.rank_tolerance * mmax);
  if (rank > 0)
    p.head(n).noalias() += Zd * delta.head(d);
  else
    p.head(n) += delta.head(d);
}

// Ratio test over the rows of levels <= k that are not held: the longest
// step alpha <= 1 along p that keeps them within their bounds, and the row
// that blocks it. Computes ap for those levels.
LexLsSolver::Impl::Blocking LexLsSolver::Impl::ratio_test(int k, int rank, double pnorm) {
  if (!(pnorm > 0.0)) return Blocking{};
  const int first_k = offset[k], end_k = offset[k + 1];
  const int d = n - rank;
  const auto Zd = wqr.Q().rightCols(d);
  const double rank_tol = settings.rank_tolerance;
  for (int j = 0; j <= k; ++j) level_product(j, p, ap);
  // (locals, not a Blocking's fields, in the loop: they stay in registers)
  double alpha = 1.0;
  int block = -1;
  RowState block_side = RowState::Inactive;
  for (int gi = 0; gi < end_k; ++gi) {
    if (state[gi] != RowState::Inactive) continue;
    const double a = ap[gi];
    if (std::abs(a) <= detail::kStepNegligible * rnorm[gi] * pnorm) continue;
    double step;
    RowState side;
    if (a > 0.0) {
      if (hi[gi] == kInfinity) continue;
      step = std::max(0.0, hi[gi] - ax[gi]) / a;
      side = RowState::Upper;
    } else {
      if (lo[gi] == -kInfinity) continue;
      step = std::max(0.0, ax[gi] - lo[gi]) / (-a);
      side = RowState::Lower;
    }
    if (step >= alpha) continue;
    if (gi < first_k) {
      // A held row must be independent of W (else it cannot block).
      if (d == 0) continue;
      load_row(gi, tmp.data());
      double proj;
      if (rank > 0) {
        zproj.head(d).noalias() = Zd.transpose() * tmp.head(n);  // into the workspace: no temporary
        proj = zproj.head(d).norm();
      } else {
        proj = tmp.head(n).norm();
      }
      if (proj <= rank_tol * rnorm[gi] * detail::kBlockingIndependenceFactor) continue;
    }
    alpha = step;
    block = gi;
    block_side = side;
  }
  return Blocking{alpha, block, block_side};
}

// x += alpha p, and a x of the rows of levels <= k with it.
void LexLsSolver::Impl::take_step(int end_k, double alpha, double pnorm) {
  x.head(n) += alpha * p.head(n);
  if (pnorm > 0.0)
    for (int gi = 0; gi < end_k; ++gi)
      if (state[gi] != RowState::Free) ax[gi] += alpha * ap[gi];
}

// The blocking row is held at the bound it reached (an earlier level's row
// enters W; it is independent by the ratio test).
void LexLsSolver::Impl::activate_blocking(const Blocking& b, int first_k) {
  hold(b.row, b.side);
  ++result.info.activations;
  if (b.row < first_k && !w_insert(b.row, wqr.size(), false)) state[b.row] = RowState::Inactive;
}

// Multiplier test of S after a full step: a row whose multiplier (its
// residual) points inside is released, or held at the other bound when the
// step took it across the interval. Returns whether any row changed.
bool LexLsSolver::Impl::release_s_rows(int q) {
  bool removed = false;
  for (int i = 0; i < q; ++i) {
    const int gi = sidx[i];
    const double res = ax[gi] - bound_of(gi);
    if ((state[gi] == RowState::Upper && res < -tol[gi]) || (state[gi] == RowState::Lower && res > tol[gi])) {
      ++result.info.deactivations;
      removed = true;
      if (state[gi] == RowState::Upper && ax[gi] < lo[gi] - tol[gi]) {
        hold(gi, RowState::Lower);
        ++result.info.activations;
      } else if (state[gi] == RowState::Lower && ax[gi] > hi[gi] + tol[gi]) {
        hold(gi, RowState::Upper);
        ++result.info.activations;
      } else {
        state[gi] = RowState::Inactive;
      }
    }
  }
  return removed;
}

// The multipliers of W's columns for the level's gradient g = A_S^T (A_S x - b)
// (the q rows of S, or the reduced level): y = -R^-1 Q1^T g, so that
// g + A_W^T y = 0 when x is stationary. Returns gscale = 1 + ||g||_inf.
double LexLsSolver::Impl::w_multipliers(int q, int rank, bool reduced) {
  const int qm = reduced ? n : q;
  const auto ASt = AST.block(0, 0, n, qm);
  if (reduced) {
    resS.head(n) = -cS.head(n);
    resS.head(n).noalias() += ASt.transpose() * x.head(n);
  } else {
    for (int i = 0; i < q; ++i) resS[i] = ax[sidx[i]] - bound_of(sidx[i]);
  }
  g.head(n).noalias() = ASt * resS.head(qm);
  const double gscale = 1.0 + g.head(n).lpNorm<Eigen::Infinity>();
  y.head(rank).noalias() = wqr.Q().leftCols(rank).transpose() * g.head(n);  // negated in place:
  y.head(rank) = -y.head(rank);                                                // -(product) would be a temporary
  detail::solve_r(wqr.R(), rank, y.data());
  return gscale;
}

// Multiplier test of W's held rows after a full step: the row with the most
// wrong sign (after kBlandAfterZeroSteps zero-length steps, the wrong row of
// smallest index) leaves W. Returns whether one left.
bool LexLsSolver::Impl::release_w_row(int q, int rank, bool reduced, int zero_steps) {
  if (!(rank > wf && q > 0)) return false;
  const double gscale = w_multipliers(q, rank, reduced);
  const bool bland = zero_steps > detail::kBlandAfterZeroSteps;
  int worst = -1;
  double worst_val = settings.dual_tolerance;
  for (int j = wf; j < rank; ++j) {
    const int gi = wqr.id(j);
    const double mu = y[j] * rnorm[gi] / gscale;
    const double wrong = state[gi] == RowState::Upper ? -mu : mu;
    if (wrong > settings.dual_tolerance && bland && (worst < 0 || gi < worst)) {
      worst = gi;
    } else if (wrong > worst_val && !bland) {
      worst_val = wrong;
      worst = gi;
    }
  }
  if (worst < 0) return false;
  state[worst] = RowState::Inactive;
  w_delete(wqr.position(worst));
  ++result.info.deactivations;
  return true;
}

}  // namespace safewalk::solver
