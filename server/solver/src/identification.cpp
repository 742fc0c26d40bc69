// The identification phase: the constraint levels, then an objective.
//
// A problem of L >= 2 levels (at most Settings::identification_levels) whose
// last level has at least n equalities (Hierarchy 1: feasibility and
// collisions, then the walk's objectives and the soft comfort rows; the
// hierarchy of time: feasibility, a collision level per sample, objectives)
// is first solved in its weighted form
//   F(x) = sum_{k < L-1} w_k/2 sum_{r in level k} dist(a_r x, [lb_r, ub_r])^2
//        + eps/2 (||Ro x - co||^2 + sum_{r in level L-1, inequality} dist(a_r x, [lb_r, ub_r])^2)
// (levels 0 .. L-1; Ro, co: the objective's equalities reduced to n rows; w_0 = 1, the later
// constraint levels kLaterLevelWeight), which is strictly convex, C1 and
// piecewise quadratic in x alone, by Newton's method with an exact line
// search (the generalized Hessian sum_S w_r a_r a_r^T + eps Ro^T Ro, S = the
// rows violated at x, w_r their level's weight). For a small eps its
// minimizer violates exactly the rows the lexicographic optimum holds at a
// bound (violated ones, and the ones the objective pushes against) when the
// weighted constraint levels agree with their order (two levels; feasible
// later levels); that set and the point start the exact cascade, which
// verifies (or corrects) them, where the cascade's active-set walk from the
// shifted guess alone takes many blocked steps on the first level
// (minimum-norm steps on slightly violated guessed rows) that the later
// levels undo.
// identify() returns false when the phase does not apply (the cascade
// then starts from the caller's guess, as without it); a phase stopped early
// (iteration budget, a singular objective) still hands over its point, where
// F is lower than at the start. Its Newton steps count as iterations and its
// changes of S as activations.
#include "lexls_impl.hpp"

#include "dense_qr.hpp"

#include <algorithm>
#include <limits>

namespace safewalk::solver {

// identify() applies: 2 .. identification_levels levels, some constraint
// rows, the last level with at least n equalities (its other rows, one- or
// two-sided, enter F weighted like the equalities).
bool LexLsSolver::Impl::identification_applies() const {
  if (num_levels < 2 || num_levels > settings.identification_levels || n == 0) return false;
  const int kl = num_levels - 1;
  if (offset[kl] == 0) return false;  // no constraint row
  int q1 = 0;
  for (int gi = offset[kl]; gi < offset[kl + 1]; ++gi) q1 += state[gi] != RowState::Free && lo[gi] == hi[gi];
  return q1 >= n;
}

// w_k of constraint level k < L - 1 in F: 1 for the first level; for a
// problem of more levels kLaterLevelWeight for the others (the last level,
// the objective, weighs eps).
double LexLsSolver::Impl::level_weight(int k) const { return k == 0 ? 1.0 : detail::kLaterLevelWeight; }

// The weight w_k of each constraint level k < L - 1 in F, row by row: idw,
// and its square root idws (the rows of hS; exactly 1 for weight 1, so that
// a two-level problem's arithmetic is the same as with a constant weight).
// The last level's weight is eps.
void LexLsSolver::Impl::set_row_weights() {
  for (int k = 0; k + 1 < num_levels; ++k) {
    const double w = level_weight(k);
    const int o = offset[k], m = offset[k + 1] - offset[k];
    idw.segment(o, m).setConstant(w);
    idws.segment(o, m).setConstant(std::sqrt(w));
  }
}

// Ro, co: the equalities of the last level (at least n: identification_applies())
// reduced by a QR, ||A_E x - b_E||^2 = ||Ro x - co||^2 + const. ro_ready
// when they are the whole level (run_level then reuses the reduction).
void LexLsSolver::Impl::reduce_last_level() {
  const int k = num_levels - 1;
  int q0 = 0;
  bool all = true;
  for (int gi = offset[k]; gi < offset[k + 1]; ++gi) {
    if (state[gi] == RowState::Free) continue;
    if (lo[gi] == hi[gi]) ++q0;
    else all = false;
  }
  reduce_equalities(k, q0);
  Ro.block(0, 0, n, n) = SR.topLeftCorner(n, n).template triangularView<Eigen::Upper>();
  co.head(n) = cS.head(n);
  ro_ready = all;
}

// The final weight eps of the objective: identification_weight times the
// ratio of the constraints' curvature to the objective's (mean squared row
// norms of each). False when either is empty (the phase does not apply).
bool LexLsSolver::Impl::identification_eps(int m0, double& eps_final) const {
  double rows2 = 0.0;
  int nr = 0;
  for (int gi = 0; gi < m0; ++gi)
    if (state[gi] != RowState::Free) {
      rows2 += rnorm[gi] * rnorm[gi];
      ++nr;
    }
  const double obj2 = Ro.block(0, 0, n, n).squaredNorm();
  if (nr == 0 || !(obj2 > 0.0)) return false;
  eps_final = settings.identification_weight * (rows2 / nr) / (obj2 / n);
  return true;
}

// a x (or a p) into out of the rows F weighs: every constraint level, and the
// last level when its inequalities are in F (with_last).
void LexLsSolver::Impl::weighted_product(bool with_last, const Eigen::Ref<const Eigen::VectorXd>& v,
                                         Eigen::VectorXd& out) const {
  for (int k = 0; k + 1 < num_levels; ++k) level_product(k, v, out);
  if (with_last) level_product(num_levels - 1, v, out);
}

// H0 = eps Ro^T Ro (lower triangle used).
void LexLsSolver::Impl::set_objective_hessian(double eps) {
  auto Rv = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>();
  H0.block(0, 0, n, n).noalias() = Ro.block(0, 0, n, n).transpose() * Rv;
  H0.block(0, 0, n, n) *= eps;
}

// The Newton system at x: the gradient hg of F, and S (the rows violated at
// x; at it == 0 also the rows the guess holds), whose rows go to hS scaled by
// the square roots of their weights w (1, or eps for the objective's
// inequalities): the generalized Hessian is H0 + hS hS^T. The rows that
// entered or left S since the last step go to hchg, for the update of H's
// Cholesky factor (newton_direction); when refactor is set or more than
// kMaxFactorUpdates rows moved, H gets the Hessian itself, to be factorized
// (hchg_count -1). Returns how many rows changed state.
int LexLsSolver::Impl::newton_system(int it, int m0, int m1, double eps, bool refactor, const ActiveSet* guess) {
  auto Rv = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>();
  hr.head(n).noalias() = Rv * x.head(n);
  hr.head(n) -= co.head(n);
  hg.head(n).noalias() = Rv.transpose() * hr.head(n);
  hg.head(n) *= eps;
  const double sqrt_eps = std::sqrt(eps);
  int changes = 0, moved = 0;
  hs_cols = 0;
  for (int gi = 0; gi < m1; ++gi) {
    const bool second = gi >= m0;  // the objective's inequalities, weighted by eps
    if (state[gi] == RowState::Free || (second && lo[gi] == hi[gi])) continue;
    const double w = second ? eps : idw[gi];
    double res = residual_at(gi, ax[gi]);
    RowState s1 = lo[gi] == hi[gi] ? RowState::Equal
                  : res > 0.0      ? RowState::Upper
                  : res < 0.0      ? RowState::Lower
                                   : RowState::Inactive;
    if (it == 0 && s1 == RowState::Inactive) {
      // The first step is the guess's: its rows are held at their bound
      // (the Newton step of the guessed active set; the line search
      // then measures it on F itself).
      const int k = row_level[gi];
      const Bound gb = guessed(k, gi - offset[k], guess);
      if (gb == Bound::Upper && std::isfinite(hi[gi])) {
        res = ax[gi] - hi[gi];
        s1 = RowState::Upper;
      } else if (gb == Bound::Lower && std::isfinite(lo[gi])) {
        res = ax[gi] - lo[gi];
        s1 = RowState::Lower;
      }
    }
    const bool was_in = state[gi] != RowState::Inactive, in = s1 != RowState::Inactive;
    if (s1 != state[gi]) ++changes;
    state[gi] = s1;
    if (in != was_in) hchg[moved++] = in ? gi + 1 : -(gi + 1);
    if (!in) continue;
    auto col = hS.col(hs_cols++).head(n);
    load_row(gi, col.data());
    hg.head(n) += (w * res) * col;
    if (second) col *= sqrt_eps;
    else if (w != 1.0) col *= idws[gi];
  }
  if (refactor || hchg_count < 0 || moved > detail::kMaxFactorUpdates) {
    hessian_to_h();
    hchg_count = -1;
  } else {
    hchg_count = moved;
  }
  return changes;
}

// H (lower triangle) = H0 + hS hS^T, the generalized Hessian at this step.
void LexLsSolver::Impl::hessian_to_h() {
  auto Hn = H.block(0, 0, n, n);
  Hn.template triangularView<Eigen::Lower>() = H0.block(0, 0, n, n);
  if (hs_cols > 0) Hn.template selfadjointView<Eigen::Lower>().rankUpdate(hS.block(0, 0, n, hs_cols));
}

// L L^T + sigma v v^T (sigma = +1 or -1) in place of the lower triangular L
// (v is overwritten). False when a pivot falls to kDowndatePivotFloor times
// its old value or below (L is then no longer a usable factor).
bool LexLsSolver::Impl::cholesky_rank_one(Eigen::Ref<Eigen::MatrixXd> L, Eigen::Ref<Eigen::VectorXd> v, double sigma) {
  const int m = static_cast<int>(L.rows());
  for (int k = 0; k < m; ++k) {
    const double lkk = L(k, k), vk = v[k];
    if (vk == 0.0) continue;  // the column is unchanged
    const double r2 = lkk * lkk + sigma * vk * vk;
    if (!(r2 > detail::kDowndatePivotFloor * detail::kDowndatePivotFloor * lkk * lkk)) return false;
    const double r = std::sqrt(r2), c = r / lkk, s = vk / lkk;
    L(k, k) = r;
    if (k + 1 == m) break;
    auto lc = L.col(k).tail(m - k - 1);
    auto vt = v.tail(m - k - 1);
    lc = (lc + (sigma * s) * vt) / c;
    vt = c * vt - s * lc;
  }
  return true;
}

// H's factor updated by the rows in hchg: the rows that entered S first
// (their updates only raise the pivots), then the downdates of those that
// left. False when a downdate lost the factor.
bool LexLsSolver::Impl::update_factor(int m0, double eps) {
  auto Hn = H.block(0, 0, n, n);
  for (int pass = 0; pass < 2; ++pass) {
    for (int j = 0; j < hchg_count; ++j) {
      const int code = hchg[j];
      if ((code > 0) != (pass == 0)) continue;
      const int gi = std::abs(code) - 1;
      load_row(gi, hv.data());
      hv.head(n) *= gi >= m0 ? std::sqrt(eps) : idws[gi];
      ++result.info.newton_factor_updates;
      if (!cholesky_rank_one(Hn, hv.head(n), code > 0 ? 1.0 : -1.0)) return false;
    }
  }
  return true;
}

// Newton direction hp: H hp = -hg, with H's Cholesky factor (lower triangle)
// updated from the last step's (update_factor) or computed in place.
// False when H is not positive definite (a singular objective) or hp not finite.
bool LexLsSolver::Impl::newton_direction(int m0, double eps) {
  auto Hn = H.block(0, 0, n, n);
  if (hchg_count < 0 || !update_factor(m0, eps)) {
    if (hchg_count >= 0) {  // a downdate lost the factor: factorize the Hessian
      ++result.info.newton_factor_losses;
      hessian_to_h();
    }
    ++result.info.newton_factorizations;
    if (!cholesky_in_place(Hn)) {
      hchg_count = -1;
      return false;
    }
  }
  hchg_count = 0;  // H is the factor of this step's Hessian
  hp.head(n) = -hg.head(n);
  Hn.template triangularView<Eigen::Lower>().solveInPlace(hp.head(n));
  Hn.template triangularView<Eigen::Lower>().transpose().solveInPlace(hp.head(n));
  return hp.head(n).allFinite();
}

// The exact line search along p = hp: phi(alpha) = F(x + alpha p), with ap
// of the rows F weighs; returns its step (0 or less: no descent).
double LexLsSolver::Impl::newton_step_length(int m0, int m1, double eps) {
  auto Rv = Ro.block(0, 0, n, n).template triangularView<Eigen::Upper>();
  p.head(n) = hp.head(n);
  weighted_product(m1 > m0, p, ap);
  hr.head(n).noalias() = Rv * p.head(n);  // Ro p
  const double c2 = eps * hr.head(n).squaredNorm();
  tmp.head(n).noalias() = Rv * x.head(n);
  tmp.head(n) -= co.head(n);
  const double c1 = eps * hr.head(n).dot(tmp.head(n));
  return exact_line_search(m0, m1, eps, c1, c2);
}

bool LexLsSolver::Impl::identify(const ActiveSet* guess) {
  if (!identification_applies()) return false;
  reduce_last_level();
  set_row_weights();
  // m0: the end of the constraint levels' rows; m1: the end of the rows F
  // weighs (the objective's inequalities too, when it has some)
  const int m0 = offset[num_levels - 1];
  const int m1 = ro_ready ? m0 : offset[num_levels];
  double eps_final = 0.0;
  if (!identification_eps(m0, eps_final)) return false;
  // Without a guess, a continuation: eps from kContinuationStart times its
  // value down by kContinuationFactor per stage, each stage from the last
  // one's minimizer. With a guess, the guess is a better start than any
  // weighted stage.
  double eps = guess == nullptr ? detail::kContinuationStart * eps_final : eps_final;
  set_objective_hessian(eps);
  int prev_changes = -1;
  bool force_rebuild = false;
  hchg_count = -1;
  auto next_stage = [&] {
    if (eps <= eps_final) return false;
    eps = std::max(eps_final, eps * detail::kContinuationFactor);
    set_objective_hessian(eps);
    force_rebuild = true;
    prev_changes = -1;
    return true;
  };
  weighted_product(m1 > m0, x, ax);
  for (int it = 0; it < detail::kMaxNewtonIterations; ++it) {
    if (out_of_budget()) break;
    const bool refactor = it % detail::kHessianRebuildPeriod == 0 || force_rebuild;
    force_rebuild = false;
    const int changes = newton_system(it, m0, m1, eps, refactor, guess);
    if (it > 0) result.info.activations += changes;  // S changes of the phase count as working-set changes
    if (it > 0 && changes == 0 && prev_changes >= 0) {  // the last full step kept S: x minimizes F
      if (next_stage()) { --it; continue; }
      break;
    }
    if (!newton_direction(m0, eps)) break;
    if (it > 0 && changes == 0 && hp.head(n).norm() <= detail::kNewtonStepNegligible * (1.0 + x.head(n).norm())) {
      if (next_stage()) { --it; continue; }
      break;  // S kept and the Newton step is round-off: x minimizes F
    }
    ++result.info.iterations;
    const double alpha = newton_step_length(m0, m1, eps);
    if (!(alpha > 0.0)) {
      if (it == 0) continue;  // the guess's step does not descend: Newton from x itself
      break;
    }
    x.head(n) += alpha * p.head(n);
    for (int gi = 0; gi < m1; ++gi) ax[gi] += alpha * ap[gi];
    prev_changes = std::abs(alpha - 1.0) <= detail::kFullStepTolerance ? changes : -1;
  }
  write_identified_set();
  return true;  // (a phase stopped early still hands over a better start: F decreased)
}

// The phase's active set, for the cascade: the rows violated at x (within
// the capacity reserved by ensure_capacity: no allocation); the rows' states
// go back to Inactive.
void LexLsSolver::Impl::write_identified_set() {
  for (int k = 0; k < num_levels; ++k) {
    id_guess.rows[k].resize(rows_a[k]);
    id_guess.bounds[k].resize(rows_b[k]);
    for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
      const int gi = offset[k] + r;
      Bound b = Bound::Inactive;
      if (state[gi] != RowState::Free) {
        const double res = residual_at(gi, ax[gi]);
        if (lo[gi] == hi[gi]) b = Bound::Equality;
        else if (res > 0.0) b = Bound::Upper;
        else if (res < 0.0) b = Bound::Lower;
        state[gi] = RowState::Inactive;
      }
      if (r < rows_a[k]) id_guess.rows[k][r] = b;
      else id_guess.bounds[k][r - rows_a[k]] = b;
    }
  }
}

// phi'(alpha) of the line search over its cnt moving rows (widx), the slopes
// sl, sr of phi' left and right of alpha, and the nearest breakpoints bl < alpha < bh.
template <bool kWeighted>
void LexLsSolver::Impl::line_search_slope(int cnt, int m0, double w1, double c1, double c2, double alpha,
                                          LineSearchPoint& pt) const {
  // (locals, not pt's fields, in the loop: they stay in registers)
  double dphi = c1 + c2 * alpha;
  double sl = c2, sr = c2;
  double bl = 0.0, bh = kInfinity;
  for (int j = 0; j < cnt; ++j) {
    const int gi = widx[j];
    const double a = ap[gi], w = gi < m0 ? (kWeighted ? idw[gi] : 1.0) : w1, wa2 = w * a * a;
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
  pt = {dphi, sl, sr, bl, bh};
}

// The minimizer of phi(alpha) = 1/2 sum_r dist(ax_r + alpha ap_r)^2 + c1 alpha + c2 alpha^2 / 2
// over alpha > 0 (phi' nondecreasing and piecewise linear): Newton steps on
// phi' inside the piece at hand, safeguarded by a bracket.
double LexLsSolver::Impl::exact_line_search(int m0, int m1, double w1, double c1, double c2) {
  return num_levels > 2 ? exact_line_search_t<true>(m0, m1, w1, c1, c2) : exact_line_search_t<false>(m0, m1, w1, c1, c2);
}

// (kWeighted: the constraint rows weigh idw, their level's weight; else 1,
// a two-level problem's first level, without the load in the hottest loop)
template <bool kWeighted>
double LexLsSolver::Impl::exact_line_search_t(int m0, int m1, double w1, double c1, double c2) {
  // the rows that move with a breakpoint ahead (alpha > 0), and their
  // breakpoints (NaN: none on that side); rows m0..m1 (the objective's
  // inequalities) weigh w1. A row without a breakpoint ahead keeps its side
  // for every alpha > 0: violated (at the bound it moves away from) its term
  // w a (ax + alpha a - bound) joins c1 and c2, else it adds nothing.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int cnt = 0;
  for (int gi = 0; gi < m1; ++gi) {
    const double a = ap[gi];
    if (state[gi] == RowState::Free || a == 0.0 || (gi >= m0 && lo[gi] == hi[gi])) continue;
    const double inv = 1.0 / a;
    const double bu = hi[gi] != kInfinity ? (hi[gi] - ax[gi]) * inv : nan;
    const double bl = lo[gi] != -kInfinity && lo[gi] != hi[gi] ? (lo[gi] - ax[gi]) * inv : nan;
    if (!(bu > 0.0) && !(bl > 0.0)) {
      const double bound = a > 0.0 ? hi[gi] : lo[gi];
      if (std::isfinite(bound)) {
        const double w = gi < m0 ? (kWeighted ? idw[gi] : 1.0) : w1;
        c1 += w * a * (ax[gi] - bound);
        c2 += w * a * a;
      }
      continue;
    }
    widx[cnt] = gi;
    lsu[cnt] = bu;
    lsl[cnt] = bl;
    ++cnt;
  }
  LineSearchPoint pt;
  line_search_slope<kWeighted>(cnt, m0, w1, c1, c2, 0.0, pt);
  if (!(pt.dphi < 0.0)) return 0.0;
  const double eps = detail::kLineSearchSlopeTolerance * std::abs(pt.dphi);
  double a_lo = 0.0, a_hi = kInfinity, alpha = 1.0;
  for (int it = 0; it < detail::kMaxLineSearchSteps; ++it) {
    line_search_slope<kWeighted>(cnt, m0, w1, c1, c2, alpha, pt);
    if (std::abs(pt.dphi) <= eps) return alpha;
    if (pt.dphi > 0.0) a_hi = alpha;
    else a_lo = alpha;
    double c;
    if (pt.dphi < 0.0) {
      c = pt.sr > 0.0 ? alpha - pt.dphi / pt.sr : pt.bh;
      if (pt.sr > 0.0 && c <= pt.bh) return c;
    } else {
      c = pt.sl > 0.0 ? alpha - pt.dphi / pt.sl : pt.bl;
      if (pt.sl > 0.0 && c >= pt.bl) return c;
    }
    if (!(c > a_lo && c < a_hi))
      c = a_hi == kInfinity ? detail::kLineSearchExpansion * std::max(alpha, 1.0)
                            : detail::kLineSearchBisection * (a_lo + a_hi);
    if (!std::isfinite(c)) break;
    alpha = c;
  }
  return a_lo;
}

}  // namespace safewalk::solver
