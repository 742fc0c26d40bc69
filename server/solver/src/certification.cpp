// Certification of a candidate active set, for any number of levels.
//
// A candidate (the warm start's active set, or the identification phase's)
// names, for every level, the rows held at a bound. certify() computes the
// lexicographic optimum *of that set* in one pass, one batch factorization
// per level, and accepts it only when the optimality conditions of every
// level hold, recomputed from the data:
//   levels 1 .. P-1: the held rows of level k, projected on the null space
//     of the held rows of the levels before it (W), continue one pivoted
//     Householder QR of W^T (the columns of C): the rows of level k go in
//     as columns Q^T a, and the block below W's rows is factorized with
//     column pivoting, its rank decided relative to each row's own norm.
//     The least-squares residuals of the level's rows come from the small
//     system in the dependent rows' unknowns, (I + K^T K) s = K^T t1 - t2,
//     K = R11^-1 R12; the point moves by Q [0; R11^-T u; 0] (in the null
//     space of W). The level's rows then split into violated ones (fixed at
//     their value for the later levels) and rows at their bound (held, with
//     a sign-checked multiplier);
//   the last level: the minimum-norm least-squares solution of its held rows
//     (or Ro, when the identification phase has reduced the level) in the
//     null space Z of every earlier held row (the pivoted QR and second
//     stage that the cascade uses);
//   conditions: a violated held row is violated on the side it is held;
//     level k's gradient g_k = sum_r a_r v_r over its violated rows equals
//     -A_W^T mu with W = the held rows of the levels before k, mu of the right
//     sign on W's rows at their bound with zero violation (free on the fixed
//     ones); at the final point every row that is not held lies within its
//     bounds and every held row is at its bound or beyond it on its held side.
// These are the KKT conditions of each level's convex problem over the
// minimizers of the levels before it (the x with the violated rows' values
// fixed and the other rows within their bounds: the violations of a
// least-squares level are the same at all its minimizers): sufficient.
// The multipliers are first the basic ones of C's factorization (one
// triangular solve); when one has a wrong sign, which in a degenerate
// optimum (more rows at a bound than the multipliers need, common in the
// hierarchy of time) says nothing of the optimum, the cone test decides:
// the fixed rows' multipliers free, the others' signs imposed, by a
// nonnegative least squares (cone_multipliers, cone_test.cpp, whose
// factorizations are continued from level to level of a pass). Both accept
// a stationarity residual of kCertifyTolerance (1e-9) of the level's own
// gradient and multiplier terms, with no absolute floor (certify_multipliers:
// a collision level's gradient is itself 1e-6 or less).
//
// A candidate that fails is repaired, not restarted: the levels before the
// first failing one are optimal at the point reached after them (checked:
// their free rows within their bounds there), so the cascade continues from
// that level with those levels' rows fixed or held, from the candidate's
// point of the failing level when it is feasible for them, else from the
// point before it. After each level the cascade solves in a repair, the
// candidate is certified again for the later levels (recertify).
#include "lexls_impl.hpp"

#include "dense_qr.hpp"

#include <algorithm>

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

int LexLsSolver::Impl::certify(const ActiveSet& cand) {
  if (n == 0 || result.info.iterations >= settings.max_iterations) return 0;  // (a pass counts as an iteration)
  ++result.info.iterations;
  int failed = certify_levels(cand);
  if (failed == num_levels) failed = certify_final_point();
  if (failed == num_levels) {
    accept_certified();
    result.info.certified_levels = num_levels;
    return num_levels;
  }
  const int kept = certification_handoff(failed);
  result.info.certified_levels = std::max(result.info.certified_levels, kept);
  return kept;
}

// States of level k's rows as the candidate holds them: equalities always;
// a guessed bound where it is finite; and a row at one of its bounds at the
// starting x (ax), which in a degenerate optimum may be what blocks an
// earlier level although the candidate does not name it (the final working
// set of a cascade drops a held row that a later fixed row makes
// dependent). Their indices into out in three groups, each in row order
// (the order in which the factorization prefers them): equalities and rows
// violated at x (the rows that will be fixed, whose multipliers are free),
// then the other guessed rows, then the rows only found at a bound; the
// groups end at cert_g1 and cert_g2. The last level's held rows are only
// least-squares terms: the candidate's, in row order. Returns how many.
int LexLsSolver::Impl::hold_candidate(int k, const ActiveSet& cand, std::vector<int>& out) {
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
  }
  int m = 0;
  if (k + 1 == num_levels) {  // the last level: a least-squares solve, no order, never held for later levels
    for (int gi = offset[k]; gi < offset[k + 1]; ++gi)
      if (state[gi] != RowState::Free && state[gi] != RowState::Inactive) out[m++] = gi;
    return m;
  }
  for (int gi = offset[k]; gi < offset[k + 1]; ++gi)
    if (state[gi] == RowState::Equal ||
        (state[gi] != RowState::Free && state[gi] != RowState::Inactive && std::abs(ax[gi] - bound_of(gi)) > tol[gi]))
      out[m++] = gi;
  cert_g1 = m;
  for (int gi = offset[k]; gi < offset[k + 1]; ++gi)
    if ((state[gi] == RowState::Lower || state[gi] == RowState::Upper) && std::abs(ax[gi] - bound_of(gi)) <= tol[gi])
      out[m++] = gi;
  cert_g2 = m;
  for (int gi = offset[k]; gi < offset[k + 1]; ++gi) {
    if (state[gi] != RowState::Inactive) continue;
    if (std::isfinite(hi[gi]) && std::abs(ax[gi] - hi[gi]) <= tol[gi]) hold(gi, RowState::Upper);
    else if (std::isfinite(lo[gi]) && std::abs(ax[gi] - lo[gi]) <= tol[gi]) hold(gi, RowState::Lower);
    else continue;
    out[m++] = gi;
  }
  return m;
}

// The candidate's point level by level, from x (in p; after level k in
// XL.col(k)), and each level's conditions that later levels cannot change:
// the sides of its violated rows and its multipliers. Returns the first
// level that fails them, num_levels when none does (the last level's
// multipliers are certify_final_point's).
int LexLsSolver::Impl::certify_levels(const ActiveSet& cand) {
  p.head(n) = x.head(n);
  cone_reset();
  for (int k = 0; k + 1 < num_levels; ++k) level_product(k, x, ax);  // (hold_candidate's rows at a bound)
  int rc = 0;  // independent columns of C: the held rows of the levels so far
  for (int k = 0; k < num_levels; ++k) {
    cert_begin[k] = rc;
    mult_count[k] = 0;
    const int m = hold_candidate(k, cand, sidx);
    const bool last = k + 1 == num_levels;
    bool ok = true;
    if (m > 0 && last) certify_last_point(m, rc);
    if (m > 0 && !last) ok = certify_level_point(m, rc);
    XL.col(k).head(n) = p.head(n);
    if (!ok || !p.head(n).allFinite()) return k;
    if (!last && m > 0 && !certify_level_multipliers(k, m)) return k;
  }
  return num_levels;
}

// Level k's m held rows (sidx) into the QR of C as columns rc, rc + 1, ...
// (see the file's comment), p moved to their least-squares point in the
// null space of the rc columns before them, and their residuals a p - b
// (cres, from the data). rc grows by the level's rank. False when a
// violated row is violated on the other side than the one it is held at,
// or the dependent rows' system is singular.
bool LexLsSolver::Impl::certify_level_point(int m, int& rc) {
  const int d = n - rc;
  auto Cn = C.topRows(n);
  auto cols = Cn.middleCols(rc, m);
  for (int j = 0; j < m; ++j) {
    const int gi = sidx[j];
    load_row(gi, cols.col(j).data());
    ctarget[j] = bound_of(gi) - cols.col(j).dot(p.head(n));
    cnorm2[j] = rnorm[gi] * rnorm[gi];
  }
  for (int i = 0; i < rc; ++i)  // Q^T a with W's reflectors
    Cn.block(i, rc, n - i, m).applyHouseholderOnTheLeft(Cn.col(i).tail(n - i - 1), tauC[i], work.data());
  // the block's pivoting reorders its columns: their part above it follows
  auto top = T.block(0, 0, rc, m);
  top = Cn.block(0, rc, rc, m);
  auto blk = Cn.block(rc, rc, d, m);
  const int r2 = detail::householder_qr(blk, cert_g1, settings.rank_tolerance, 0.0, true, tauC.segment(rc, m),
                                        permC.segment(rc, m), norm2.head(m), orig2.head(m), work.data(),
                                        cnorm2.data(), cert_g2);
  for (int i = 0; i < m && rc > 0; ++i) Cn.col(rc + i).head(rc) = top.col(permC[rc + i]);
  const int nd = m - r2;  // rows dependent on W and on the level's other rows
  if (nd > n) return false;
  // the targets in pivoted order; residuals u = t1 - K s, (I + K^T K) s = K^T t1 - t2,
  // K = R11^-1 R12: the residual of pivoted row i is -(K s)_i (i < r2) or s_(i - r2)
  for (int i = 0; i < m; ++i) t[i] = ctarget[permC[rc + i]];
  auto u = y.head(r2);
  u = t.head(r2);
  if (nd > 0) {
    auto K = B.block(0, 0, r2, nd);
    K = blk.block(0, r2, r2, nd);
    blk.topLeftCorner(r2, r2).template triangularView<Eigen::Upper>().solveInPlace(K);
    auto Hd = Hs.block(0, 0, nd, nd);
    Hd.template triangularView<Eigen::Lower>() = K.transpose() * K;
    Hd.diagonal().array() += 1.0;
    auto sv = resS.segment(r2, nd);
    sv.noalias() = K.transpose() * t.head(r2);
    sv -= t.segment(r2, nd);
    if (!cholesky_in_place(Hd)) return false;
    Hd.template triangularView<Eigen::Lower>().solveInPlace(sv);
    Hd.template triangularView<Eigen::Lower>().transpose().solveInPlace(sv);
    u.noalias() -= K * sv;
  }
  // p += Q [0; R11^-T u; 0]
  auto dx = ppart.head(n);
  dx.setZero();
  dx.segment(rc, r2) = u;
  detail::solve_rt(blk, r2, dx.data() + rc);
  detail::apply_q(Cn, tauC.head(rc + r2), rc + r2, dx, work.data());
  p.head(n) += dx;
  // the residuals at the point, from the data; a violated row on its held side
  for (int j = 0; j < m; ++j) {
    const int gi = sidx[j];
    load_row(gi, tmp.data());
    const double v = tmp.head(n).dot(p.head(n)) - bound_of(gi);
    cres[gi] = v;
    if (std::abs(v) <= tol[gi] || state[gi] == RowState::Equal) continue;
    if ((state[gi] == RowState::Upper && v < 0.0) || (state[gi] == RowState::Lower && v > 0.0)) return false;
  }
  for (int i = 0; i < r2; ++i) widx[rc + i] = sidx[permC[rc + i]];
  rc += r2;
  return true;
}

// The last level's point: p += Z y, Z the null space of the rc columns of C,
// y the minimum-norm least-squares solution of the level's m held rows
// (sidx; or Ro when it is the whole level).
void LexLsSolver::Impl::certify_last_point(int m, int rc) {
  const int d = n - rc;
  if (d == 0) return;
  const auto Cn = C.topRows(n);
  auto Zd = Z.block(0, 0, n, d);
  detail::form_null_basis(Cn, tauC.head(rc), rc, Zd, work.data());
  int qm = 0;
  if (ro_ready) {
    qm = n;
    M.block(0, 0, n, d).noalias() = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * Zd;
    t.head(n) = co.head(n);
    t.head(n).noalias() -= Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * p.head(n);
  } else {
    qm = m;
    for (int i = 0; i < m; ++i) {
      load_row(sidx[i], tmp.data());
      M.row(i).head(d).noalias() = tmp.head(n).transpose() * Zd;
      t[i] = bound_of(sidx[i]) - tmp.head(n).dot(p.head(n));
    }
  }
  cod_solve(qm, d, 0.0);
  p.head(n).noalias() += Zd * delta.head(d);
}

// Level k's gradient over its violated held rows (cres), into hg, and its
// multipliers against the held rows of the levels before it.
bool LexLsSolver::Impl::certify_level_multipliers(int k, int m) {
  hg.head(n).setZero();
  double scale = 0.0;
  bool violated = false;
  for (int j = 0; j < m; ++j) {
    const int gi = sidx[j];
    if (std::abs(cres[gi]) <= tol[gi]) continue;
    add_to_gradient(gi, cres[gi], scale);
    violated = true;
  }
  return !violated || certify_multipliers(k, scale);
}

// hg += v a_gi, the gradient of a level's least squares over its row gi of
// residual v = a_gi p - b at the point p; scale += (|v| + dv) ||a_gi||, dv
// the round-off that v can carry (kViolationRoundoff (|a_gi| |p| + |b|)):
// the level's sum_r (|v_r| + dv_r) ||a_r||, the size of its gradient's terms.
void LexLsSolver::Impl::add_to_gradient(int gi, double v, double& scale) {
  load_row(gi, tmp.data());
  hg.head(n) += v * tmp.head(n);
  const double dot_bound = tmp.head(n).cwiseAbs().dot(p.head(n).cwiseAbs());
  const double dv = detail::kViolationRoundoff * (dot_bound + std::abs(bound_of(gi)));
  scale += (std::abs(v) + dv) * rnorm[gi];
}

// The final point p: every row that is not held within its bounds, every
// held row at its bound or beyond it on its held side, and the last level's
// multipliers. Returns the first level whose optimality the point breaks
// (for a free row pushed out of its bounds: the first level whose point
// has it out), num_levels when none.
int LexLsSolver::Impl::certify_final_point() {
  for (int k = 0; k < num_levels; ++k) level_product(k, p, ax);
  int bad = num_levels;
  for (int gi = 0; gi < offset[num_levels]; ++gi) {
    const RowState s = state[gi];
    if (s == RowState::Free) continue;
    const int k = row_level[gi];
    if (s == RowState::Inactive) {
      if (std::abs(residual_at(gi, ax[gi])) > tol[gi]) bad = std::min(bad, first_level_violating(gi));
      continue;
    }
    const double dv = ax[gi] - bound_of(gi);
    if ((s == RowState::Upper && dv < -tol[gi]) || (s == RowState::Lower && dv > tol[gi])) bad = std::min(bad, k);
  }
  if (bad < num_levels) return bad;
  // the last level's gradient at p (its equalities through Ro when reduced)
  const int kl = num_levels - 1;
  const bool use_ro = ro_ready;
  hg.head(n).setZero();
  double scale = 0.0;
  for (int gi = offset[kl]; gi < offset[kl + 1]; ++gi) {
    if (state[gi] == RowState::Free || state[gi] == RowState::Inactive) continue;
    if (use_ro && state[gi] == RowState::Equal) continue;
    add_to_gradient(gi, ax[gi] - bound_of(gi), scale);
  }
  if (use_ro) {
    hr.head(n).noalias() = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>() * p.head(n);
    for (int i = 0; i < n; ++i)  // |Ro| |p|, the round-off bound of Ro p
      hp[i] = Ro.row(i).segment(i, n - i).cwiseAbs().dot(p.segment(i, n - i).cwiseAbs());
    hr.head(n) -= co.head(n);
    scale += hr.head(n).lpNorm<1>() + detail::kViolationRoundoff * (co.head(n).lpNorm<1>() + hp.head(n).sum());
    hg.head(n).noalias() += Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>().transpose() * hr.head(n);
  }
  return certify_multipliers(kl, scale) ? num_levels : kl;
}

// The first level at whose point (XL) the free row gi of level k is out of
// its bounds (k itself when none is: round-off between the points).
int LexLsSolver::Impl::first_level_violating(int gi) {
  const int k = row_level[gi];
  load_row(gi, tmp.data());
  for (int j = k; j < num_levels; ++j)
    if (std::abs(residual_at(gi, tmp.head(n).dot(XL.col(j).head(n)))) > tol[gi]) return j;
  return k;
}

// Level k's multipliers for its gradient hg: A_W^T mu = -hg over W = the
// cert_begin[k] columns of C before the level, the basic solution (the
// dependent rows' 0), kept for Info's KKT residual; their signs on W's rows
// at their bound with zero violation (not on fixed ones: violated rows and
// equalities), and the stationarity residual hg + A_W^T mu recomputed from
// the rows. scale: the level's sum_r (|v_r| + dv_r) ||a_r|| (add_to_gradient).
// Both tests are relative to the level's own terms, with no absolute floor:
// the signs to the dual tolerance of min(scale, 1 + |g|), the stationarity residual to
// kCertifyTolerance of the gradient's and the multipliers' terms (a collision
// level's gradient is often 1e-6 or less: "1 +" would accept nearly any
// multipliers there).
bool LexLsSolver::Impl::certify_multipliers(int k, double scale) {
  const int rb = cert_begin[k];
  const auto Cn = C.topRows(n);
  auto c = hp.head(n);
  c = -hg.head(n);
  detail::apply_qt(Cn, tauC.head(rb), rb, c, work.data());
  detail::solve_r(Cn, rb, c.data());
  const double gscale = std::max(std::min(scale, 1.0 + hg.head(n).lpNorm<Eigen::Infinity>()), detail::kTinyNorm);
  cone_scale = gscale;
  for (int i = 0; i < rb; ++i) widx2[i] = widx[i];
  int r = rb;
  double factor = 1.0;
  if (wrong_sign(r, gscale)) {
    r = cone_multipliers(k);
    factor = detail::kNnlsResidualFactor;
  }
  if (r < 0 || wrong_sign(r, gscale)) return false;
  double mscale = 0.0;
  hr.head(n) = hg.head(n);
  int* rows = mult_row.data() + static_cast<std::size_t>(k) * n;
  double* vals = mult_val.data() + static_cast<std::size_t>(k) * n;
  for (int i = 0; i < r; ++i) {
    const int gi = widx2[i];
    rows[i] = gi;
    vals[i] = c[i];
    load_row(gi, tmp.data());
    hr.head(n) += c[i] * tmp.head(n);
    mscale = std::max(mscale, std::abs(c[i]) * rnorm[gi]);
  }
  mult_count[k] = r;
  return hr.head(n).lpNorm<Eigen::Infinity>() <= factor * detail::kCertifyTolerance * (scale + mscale);
}

// Whether a multiplier c_i of the rows widx2[0, r) has the wrong sign: a
// row at its bound with zero violation (not a fixed one: violated, or an
// equality, whose multiplier is free) held at its upper bound needs
// mu >= 0, at its lower bound mu <= 0, to the dual tolerance.
bool LexLsSolver::Impl::wrong_sign(int r, double gscale) const {
  for (int i = 0; i < r; ++i) {
    const int gi = widx2[i];
    if (std::abs(cres[gi]) > tol[gi] || state[gi] == RowState::Equal) continue;
    const double mu = hp[i] * rnorm[gi] / gscale;
    if ((state[gi] == RowState::Upper ? -mu : mu) > settings.dual_tolerance) return true;
  }
  return false;
}

// Certified: x is the point, and the rows take the states a finished cascade
// leaves (ax is at the point).
void LexLsSolver::Impl::accept_certified() {
  x.head(n) = p.head(n);
  for (int gi = 0; gi < offset[num_levels]; ++gi) {
    const RowState s = state[gi];
    if (s == RowState::Free || s == RowState::Inactive) continue;
    held[gi] = detail::bound_of_state(s);
    fix_if_off_bound(gi);
  }
}

// The repair of a candidate whose level kf fails: the cascade continues
// from the latest level k <= kf whose earlier levels are optimal at a point
// of the candidate (XL: after level k, else after level k - 1): their free
// rows within their bounds there. Returns k, with x at that point and the
// earlier levels' rows fixed or held; 0 (x and every state as before the
// certification) when no level before kf can be kept.
int LexLsSolver::Impl::certification_handoff(int kf) {
  for (int k = std::min(kf, num_levels - 1); k > 0; --k)
    for (int j = k; j >= k - 1; --j)
      if (prefix_feasible(k, j)) {
        adopt_prefix(k, j);
        return k;
      }
  for (int gi = 0; gi < offset[num_levels]; ++gi)
    if (state[gi] != RowState::Free) state[gi] = RowState::Inactive;  // as prepare() left them
  for (int k = 0; k < num_levels; ++k) mult_count[k] = 0;
  return 0;
}

// Whether the free rows of the levels before k lie within their bounds at
// the candidate's point after level j (their a x into ax).
bool LexLsSolver::Impl::prefix_feasible(int k, int j) {
  for (int l = 0; l < k; ++l) level_product(l, XL.col(j), ax);
  for (int gi = 0; gi < offset[k]; ++gi)
    if (state[gi] == RowState::Inactive && std::abs(residual_at(gi, ax[gi])) > tol[gi]) return false;
  return true;
}

// x at the candidate's point after level j (ax of the levels before k at
// it); the levels before k finished as the cascade finishes them, the later
// ones as prepare() left them.
void LexLsSolver::Impl::adopt_prefix(int k, int j) {
  x.head(n) = XL.col(j).head(n);
  for (int gi = 0; gi < offset[k]; ++gi) {
    const RowState s = state[gi];
    if (s == RowState::Free || s == RowState::Inactive) continue;
    held[gi] = detail::bound_of_state(s);
    fix_if_off_bound(gi);
  }
  for (int gi = offset[k]; gi < offset[num_levels]; ++gi)
    if (state[gi] != RowState::Free) state[gi] = RowState::Inactive;
  for (int l = k; l < num_levels; ++l) mult_count[l] = 0;
  s_current = false;
}

}  // namespace safewalk::solver

namespace safewalk::solver {

// The repair's re-certification: the cascade has solved the levels before k1
// (their rows fixed or held as it left them, x their optimum); the candidate
// (repair_cand) is certified again with those levels' states in place of its
// own, for the levels from k1 on. A pass that certifies the rest ends the
// solve; any other returns the cascade to its state before the pass (the
// cascade continuing from a later level that a pass kept, with the pass's
// states on the levels before it, gave the hierarchy of time an answer
// whose first level is violated: docs/decisions.md). Returns the level the
// cascade goes on from.
int LexLsSolver::Impl::recertify(int k1) {
  ++recertifications;
  for (int k = 0; k < num_levels; ++k) {
    const bool own = k >= k1;
    auto& rows = repair_guess.rows[k];
    auto& bounds = repair_guess.bounds[k];
    rows.resize(rows_a[k]);
    bounds.resize(rows_b[k]);
    for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
      const int gi = offset[k] + r;
      Bound b = Bound::Inactive;
      if (own) b = guessed(k, r, repair_cand);
      else if (state[gi] != RowState::Free && state[gi] != RowState::Inactive) b = held[gi];
      (r < rows_a[k] ? rows[r] : bounds[r - rows_a[k]]) = b;
    }
  }
  for (int k = num_levels; k < static_cast<int>(repair_guess.rows.size()); ++k) {
    repair_guess.rows[k].clear();
    repair_guess.bounds[k].clear();
  }
  repair_backup(false);
  const int kept = certify(repair_guess);
  if (kept == num_levels) return kept;
  repair_backup(true);
  return k1;
}

// Saves (restore false) or restores the cascade's state that a pass changes:
// the rows' states, bounds held, fixed values and a x, x, and the multipliers
// kept for Info.
void LexLsSolver::Impl::repair_backup(bool restore) {
  const int rows = offset[num_levels];
  const int mult = num_levels * n;
  const auto keep = [restore](auto& live, auto& saved, int count) {
    if (restore) std::copy_n(saved.begin(), count, live.begin());
    else std::copy_n(live.begin(), count, saved.begin());
  };
  keep(state, bk_state, rows);
  keep(held, bk_held, rows);
  keep(fixed, bk_fixed, rows);
  keep(ax, bk_ax, rows);
  keep(x, bk_x, n);
  keep(mult_row, bk_mult_row, mult);
  keep(mult_val, bk_mult_val, mult);
  keep(mult_count, bk_mult_count, num_levels);
}

}  // namespace safewalk::solver
