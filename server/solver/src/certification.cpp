// Certification of a candidate active set (two-level problems).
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
#include "lexls_impl.hpp"

#include "dense_qr.hpp"

namespace safewalk::solver {

// Whether the warm start's x looks like the answer of its active set, the
// test that a certification of the guess is worth its factorization: on
// level 1, every guessed row at or beyond its bound, every other row within
// its bounds, and the violations balanced (sum_r a_r v_r = 0: x minimizes
// the level's least squares). A problem's own answer passes; a crowd
// period's shifted guess violates the rows of the sample that entered the
// horizon, and a walk's shifted guess violates two or three guessed rows
// slightly without balance (both would fail certification, at the cost of a
// factorization).
bool LexLsSolver::Impl::guess_is_consistent(const ActiveSet& guess) {
  level_product(0, x, ax);
  g.head(n).setZero();
  double scale = 0.0;
  for (int gi = offset[0]; gi < offset[1]; ++gi) {
    if (state[gi] == RowState::Free) continue;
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
  return g.head(n).lpNorm<Eigen::Infinity>() <= detail::kGuessBalance * (1.0 + scale);
}

bool LexLsSolver::Impl::certify(const ActiveSet& cand) {
  if (n == 0 || num_levels != 2) return false;
  if (certify_set(cand)) return true;
  for (int gi = offset[0]; gi < offset[2]; ++gi)
    if (state[gi] != RowState::Free) state[gi] = RowState::Inactive;  // as prepare() left them
  return false;
}

// States of level k's rows as the candidate holds them (equalities always;
// a guessed bound only where it is finite); their indices into out, in row
// order. Returns how many.
int LexLsSolver::Impl::hold_candidate(int k, const ActiveSet& cand, std::vector<int>& out) {
  int m = 0;
  for (int gi = offset[k]; gi < offset[k + 1]; ++gi) {
    if (state[gi] == RowState::Free) continue;
    RowState s = RowState::Inactive;
    if (lo[gi] == hi[gi]) {
      s = RowState::Equal;
    } else {
      const Bound gb = guessed(k, gi - offset[k], &cand);
      if (gb == Bound::Upper && std::isfinite(hi[gi])) s = RowState::Upper;
      else if (gb == Bound::Lower && std::isfinite(lo[gi])) s = RowState::Lower;
    }
    state[gi] = s;
    if (s != RowState::Inactive) out[m++] = gi;
  }
  return m;
}

bool LexLsSolver::Impl::certify_set(const ActiveSet& cand) {
  // V, the held rows of level 1, in row order (widx)
  const int m = hold_candidate(0, cand, widx);
  if (m == 0) return false;  // a feasible level with nothing held: the cascade costs nothing there
  int r1 = 0;
  if (!certify_level1_point(m, r1)) return false;
  // level 2: the held rows (equalities; inequalities the candidate holds)
  const int q2 = hold_candidate(1, cand, sidx);
  certify_level2_point(q2, r1);
  if (!p.head(n).allFinite()) return false;
  // checks at the point, from the data
  level_product(0, p, ax);
  level_product(1, p, ax);
  if (!certify_level1_conditions()) return false;
  if (!certify_level2_conditions()) return false;
  if (!certify_multipliers(r1)) return false;
  accept_certified(r1);
  return true;
}

// Level 1's point x1 (in ppart) of the m rows of V (widx): the pivoted QR of
// A_V^T in C (rank r1), the least-squares residuals of V's rows in resS
// (pivoted order), and their signs checked. False when V is empty of rank,
// too dependent, or a violated row is held on the wrong side.
bool LexLsSolver::Impl::certify_level1_point(int m, int& r1) {
  auto Cv = C.block(0, 0, n, m);
  for (int j = 0; j < m; ++j) load_row(widx[j], Cv.col(j).data());
  r1 = detail::householder_qr(Cv, 0, settings.rank_tolerance, 0.0, true, tauC.head(m), permC.head(m),
                              norm2.head(m), orig2.head(m), work.data());
  const int nd = m - r1;  // dependent rows
  if (r1 == 0 || nd > n) return false;
  // bb = P^T b; residuals of the least squares: u = bb1 - K s, (I + K^T K) s = K^T bb1 - bb2,
  // K = R11^-1 R12; the residual of pivoted row i is -(K s)_i (i < r1) or s_(i - r1)
  for (int i = 0; i < m; ++i) {
    const int gi = widx[permC[i]];
    t[i] = state[gi] == RowState::Upper ? hi[gi] : lo[gi];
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
    if ((state[gi] == RowState::Upper && v < 0.0) || (state[gi] == RowState::Lower && v > 0.0)) return false;
  }
  return true;
}

// The point xs = x1 + Z y (in p): y the minimum-norm least-squares solution
// of level 2's q2 held rows (sidx; or Ro when it is the whole level) in the
// null space Z of V's r1 independent rows.
void LexLsSolver::Impl::certify_level2_point(int q2, int r1) {
  const int d = n - r1;
  const auto Cv = C.block(0, 0, n, r1);
  const auto x1 = ppart.head(n);
  auto xs = p.head(n);
  xs = x1;
  if (!(d > 0 && q2 > 0)) return;
  auto Zd = Z.block(0, 0, n, d);
  detail::form_null_basis(Cv, tauC.head(r1), r1, Zd, work.data());
  int qm = 0;
  if (ro_ready) {
    qm = n;
    M.block(0, 0, n, d).noalias() = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * Zd;
    t.head(n) = co.head(n);
    t.head(n).noalias() -= Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * x1;
  } else {
    qm = q2;
    for (int i = 0; i < q2; ++i) {
      load_row(sidx[i], tmp.data());
      M.row(i).head(d).noalias() = tmp.head(n).transpose() * Zd;
      t[i] = (state[sidx[i]] == RowState::Upper ? hi[sidx[i]] : lo[sidx[i]]) - tmp.head(n).dot(x1);
    }
  }
  cod_solve(qm, d, 0.0);
  xs.noalias() += Zd * delta.head(d);
}

// Level 1 at the point (ax): its other rows within their bounds, its held
// rows at their bound or violated on the held side, and its violations
// balanced (g = sum over its violated rows of a_r v_r = 0).
bool LexLsSolver::Impl::certify_level1_conditions() {
  g.head(n).setZero();
  double g1scale = 0.0;
  for (int gi = offset[0]; gi < offset[1]; ++gi) {
    if (state[gi] == RowState::Free) continue;
    const double v = residual_at(gi, ax[gi]);
    if (state[gi] == RowState::Inactive) {
      if (std::abs(v) > tol[gi]) return false;
      continue;
    }
    const double dv = ax[gi] - bound_of(gi);  // the residual as held
    if (std::abs(dv) <= tol[gi]) continue;     // at its bound
    if (state[gi] != RowState::Equal && std::abs(v - dv) > tol[gi]) return false;  // held on the wrong side
    load_row(gi, tmp.data());
    g.head(n) += dv * tmp.head(n);
    g1scale += std::abs(dv) * rnorm[gi];
  }
  return g.head(n).lpNorm<Eigen::Infinity>() <= detail::kCertifyTolerance * (1.0 + g1scale);
}

// Level 2 at the point (ax): its held rows outside or at their bound on the
// held side, its other rows inside; its gradient into hg.
bool LexLsSolver::Impl::certify_level2_conditions() {
  const bool use_ro = ro_ready;
  hg.head(n).setZero();
  for (int gi = offset[1]; gi < offset[2]; ++gi) {
    if (state[gi] == RowState::Free) continue;
    const double v = residual_at(gi, ax[gi]);
    if (state[gi] == RowState::Inactive) {
      if (std::abs(v) > tol[gi]) return false;
      continue;
    }
    const double dv = ax[gi] - bound_of(gi);
    if (state[gi] == RowState::Upper && dv < -tol[gi]) return false;  // inside: not a term
    if (state[gi] == RowState::Lower && dv > tol[gi]) return false;
    if (use_ro && state[gi] == RowState::Equal) continue;  // in Ro below
    load_row(gi, tmp.data());
    hg.head(n) += dv * tmp.head(n);
  }
  if (use_ro) {
    const auto xs = p.head(n);
    hr.head(n).noalias() = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * xs;
    hr.head(n) -= co.head(n);
    hg.head(n).noalias() += Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>().transpose() * hr.head(n);
  }
  return true;
}

// Level 2's multipliers: A_V^T mu = -g2, the basic solution (dependent rows
// 0), into hp; their signs on V0 and the stationarity residual g2 + A_V^T mu.
bool LexLsSolver::Impl::certify_multipliers(int r1) {
  const auto Cv = C.block(0, 0, n, r1);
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
    if (std::abs(ax[gi] - bound_of(gi)) > tol[gi] || state[gi] == RowState::Equal) continue;  // V+: a free multiplier
    const double mu = c[i] * rnorm[gi] / gscale;
    if ((state[gi] == RowState::Upper ? -mu : mu) > settings.dual_tolerance) return false;
  }
  return hr.head(n).lpNorm<Eigen::Infinity>() <= detail::kCertifyTolerance * (gscale + mscale);
}

// Certified: x is the point, and the rows take the states a finished cascade
// leaves; level 2's multipliers (hp, of V's r1 independent rows) are kept
// for Info's KKT residual.
void LexLsSolver::Impl::accept_certified(int r1) {
  x.head(n) = p.head(n);
  for (int gi = offset[0]; gi < offset[2]; ++gi) {
    const RowState s = state[gi];
    if (s == RowState::Free || s == RowState::Inactive) continue;
    held[gi] = detail::bound_of_state(s);
    fix_if_off_bound(gi);
  }
  mult_count[1] = r1;
  for (int i = 0; i < r1; ++i) {
    mult_row[static_cast<std::size_t>(n) + i] = widx[permC[i]];
    mult_val[static_cast<std::size_t>(n) + i] = hp[i];
  }
  ++result.info.iterations;
}

}  // namespace safewalk::solver
