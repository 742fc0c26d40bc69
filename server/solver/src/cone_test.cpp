// The cone test of a certification pass (certification.cpp): the multipliers
// of a level whose basic multipliers have a wrong sign.
//
// Level k is optimal when its gradient g lies in the cone
//   -g = sum_F mu_f a_f + sum_H nu_j s_j a_j,   nu >= 0,
// F the fixed rows of the levels before k (violated rows and equalities:
// free multipliers), H their rows at a bound with zero violation (s_j = +1
// at the upper bound, -1 at the lower one). With Q_F R_F the QR of A_F^T,
// the free part is eliminated and the test is the nonnegative least squares
//   min || P (g + E nu) ||,  nu >= 0,  E = [s_j a_j],  P the projection off F,
// (Lawson-Hanson) in the last n - rank(F) coordinates of Q_F^T.
//
// Both sets only grow from level to level of one pass (the rows of level j
// are fixed or held once its point is known), so nothing is rebuilt:
//   - the QR of A_F^T (CF) is continued: the fixed rows of a new level enter
//     as columns Q_F^T a, the block below the earlier rows is factorized with
//     column pivoting, the rank decided relative to each row's own norm (a
//     fixed row in the span of the earlier ones is implied by them);
//   - E off F (NE) keeps its columns: the new reflectors are applied to the
//     columns already there, and a new level's rows at a bound enter with all
//     of them;
//   - the nonnegative least squares starts from the passive set of the
//     pass's previous cone test (the levels' multipliers are carried mostly
//     by the same rows: the halfspaces of consecutive samples, the CoP rows
//     of one foot), kept where its least-squares values are positive; its
//     passive least squares is a Cholesky factor of the passive columns'
//     Gram matrix, so that a column that leaves costs no inner product.
#include "lexls_impl.hpp"

#include "dense_qr.hpp"

namespace safewalk::solver {

// A new certification pass: no level in the cone test's factorizations.
void LexLsSolver::Impl::cone_reset() {
  cone_levels = 0;
  cone_rf = 0;
  cone_nh = 0;
  cone_warm = 0;
}

// Level j's held rows into the cone test's factorizations: its fixed rows
// continue the QR of A_F^T (and their reflectors are applied to NE's
// columns), then its rows at a bound enter NE, signed, off every fixed row.
void LexLsSolver::Impl::cone_add_level(int j) {
  auto CFn = CF.topRows(n);
  auto NEn = NE.topRows(n);
  const int rf0 = cone_rf;
  int m = 0;
  for (int gi = offset[j]; gi < offset[j + 1]; ++gi) {
    const RowState s = state[gi];
    if (s == RowState::Free || s == RowState::Inactive) continue;
    if (s != RowState::Equal && std::abs(cres[gi]) <= tol[gi]) continue;
    load_row(gi, CFn.col(rf0 + m).data());
    cnorm2[m] = rnorm[gi] * rnorm[gi];
    sidx2[m++] = gi;
  }
  if (m > 0 && rf0 < n) {
    for (int c = rf0; c < rf0 + m; ++c) detail::reflect_qt(CFn, tauF, rf0, CFn.col(c).data());
    // the block's pivoting reorders its columns: their part above it follows
    auto top = T.block(0, 0, rf0, m);
    top = CFn.block(0, rf0, rf0, m);
    auto blk = CFn.block(rf0, rf0, n - rf0, m);
    const int r2 = detail::householder_qr(blk, m, settings.rank_tolerance, 0.0, true, tauF.segment(rf0, m),
                                          permF.segment(rf0, m), norm2.head(m), orig2.head(m), work.data(),
                                          cnorm2.data());
    for (int i = 0; i < r2; ++i) {
      if (rf0 > 0) CFn.col(rf0 + i).head(rf0) = top.col(permF[rf0 + i]);
      cf_row[rf0 + i] = sidx2[permF[rf0 + i]];
    }
    for (int c = 0; c < cone_nh; ++c)
      for (int i = rf0; i < rf0 + r2; ++i) detail::reflect(&CFn(std::min(i + 1, n - 1), i), tauF[i], &NEn(i, c), n - i);
    cone_rf = rf0 + r2;
  }
  for (int gi = offset[j]; gi < offset[j + 1]; ++gi) {
    const RowState s = state[gi];
    if (s != RowState::Lower && s != RowState::Upper) continue;
    if (std::abs(cres[gi]) > tol[gi]) continue;
    auto col = NEn.col(cone_nh);
    load_row(gi, col.data());
    if (s == RowState::Lower) col = -col;
    detail::reflect_qt(CFn, tauF, cone_rf, col.data());
    ne_row[cone_nh++] = gi;
  }
}

// Level k's multipliers from the cone test (see the file's comment), into hp
// (rows widx2: the independent fixed rows first, then the rows at a bound
// that took a multiplier). Returns their count, -1 when the projected
// gradient is not in the cone.
int LexLsSolver::Impl::cone_multipliers(int k) {
  while (cone_levels < k) cone_add_level(cone_levels++);
  const int rf = cone_rf, nh = cone_nh, d = n - rf;
  const auto CFn = CF.topRows(n);
  // f = -Q_F^T g: its last d entries are the projected problem's right-hand side
  auto f = nn_f.head(n);
  f = -hg.head(n);
  detail::reflect_qt(CFn, tauF, rf, f.data());
  if (nnls(NE.block(rf, 0, d, nh), f.tail(d), nh) < 0) return -1;
  // the rows at a bound that took a multiplier, then the fixed rows' from
  // R_F mu_F = (Q_F^T (-g - sum_j mu_j a_j))_(1..rf)
  auto c = hp.head(n);
  c.setZero();
  hr.head(n) = -hg.head(n);
  int cnt = rf;
  for (int j = 0; j < nh; ++j) {
    if (!(nn_x[j] > 0.0)) continue;
    const int gi = ne_row[j];
    const double mu = state[gi] == RowState::Upper ? nn_x[j] : -nn_x[j];
    load_row(gi, tmp.data());
    hr.head(n) -= mu * tmp.head(n);
    if (cnt >= n) return -1;
    widx2[cnt] = gi;
    c[cnt++] = mu;
  }
  detail::reflect_qt(CFn, tauF, rf, hr.data());
  c.head(rf) = hr.head(rf);
  detail::solve_r(CFn, rf, c.data());
  for (int i = 0; i < rf; ++i) widx2[i] = cf_row[i];
  return cnt;
}

// min ||E nu - f||, nu >= 0 (Lawson-Hanson; E is d x h). The passive
// columns' least squares is solved by the semi-normal equations: their Gram
// matrix (nn_G, one column per passive column, in the order of nn_pidx) and
// its Cholesky factor U^T U (nn_U, upper), so that a column that enters costs
// its inner products with the passive ones and one column of U, and columns
// that leave cost only the columns of U after the first one that left
// (their Gram entries are kept). The final point is refined once by the
// corrected semi-normal equations (dnu from U^T U dnu = E_P^T r), which
// gives it the accuracy of a QR solve. It starts from the previous cone
// test's passive set (nn_warm, cone_warm columns; every one is still a
// column of E), less the columns whose least-squares values are not
// positive. nu into nn_x, the passive set into nn_warm. Returns how many are
// passive, -1 when the residual is not small against the level's gradient
// terms (cone_scale; the caller's stationarity test
// decides with the full rows; this is its search).
int LexLsSolver::Impl::nnls(const Eigen::Ref<const Eigen::MatrixXd>& E, const Eigen::Ref<const Eigen::VectorXd>& f,
                            int h) {
  const int d = static_cast<int>(E.rows());
  for (int j = 0; j < h; ++j) {
    nn_x[j] = 0.0;
    nn_state[j] = 0;  // 0: at zero, 1: passive, 2: dependent on the passive ones
  }
  // the search enters columns of gradient above 1e-9 (1 + |f|); the residual
  // is accepted relative to the level's gradient terms with no "1 +" floor
  // (certify_multipliers), at most 1 + |f|
  const double fenter = 1.0 + f.lpNorm<Eigen::Infinity>();
  const double fscale = std::min(cone_scale, fenter);
  const double dep2 = detail::kNnlsGramDependence * detail::kNnlsGramDependence;
  auto r = nn_r.head(d);
  int np = 0;
  // column i of U from column i of the Gram matrix; false when the passive
  // column i depends on the ones before it
  const auto factor_column = [&](int i) {
    for (int j = 0; j < i; ++j)
      nn_U(j, i) = (nn_G(j, i) - nn_U.col(j).head(j).dot(nn_U.col(i).head(j))) / nn_U(j, j);
    const double s = nn_G(i, i) - nn_U.col(i).head(i).squaredNorm();
    if (!(s > dep2 * nn_G(i, i))) return false;
    nn_U(i, i) = std::sqrt(s);
    return true;
  };
  // column j of E as the passive column at position np, unless it depends
  // on the ones before it (then it is marked dependent)
  const auto enter = [&](int j) {
    if (np >= d) {  // d passive columns span the space
      nn_state[j] = 2;
      return false;
    }
    const auto e = E.col(j);
    for (int i = 0; i < np; ++i) nn_G(i, np) = E.col(nn_pidx[i]).dot(e);
    nn_G(np, np) = e.squaredNorm();
    if (!factor_column(np)) {
      nn_state[j] = 2;
      return false;
    }
    nn_bp[np] = e.dot(f);
    nn_pidx[np++] = j;
    nn_state[j] = 1;
    return true;
  };
  // the passive positions nn_keep[0, count) (increasing) are the new passive
  // set: their Gram entries, values and columns move down to their new
  // positions. Returns the first position that changed (count when none).
  const auto move_kept = [&](int count) {
    int first = count;
    for (int a = 0; a < count; ++a) {
      const int oa = nn_keep[a];
      if (oa == a) continue;
      if (first == count) first = a;
      for (int b = 0; b <= a; ++b) nn_G(b, a) = nn_G(nn_keep[b], oa);
      nn_bp[a] = nn_bp[oa];
      nn_pidx[a] = nn_pidx[oa];
    }
    np = count;
    return first;
  };
  // the new passive set nn_keep[0, count), with U factorized again from the
  // first position that changed (a column that turns out dependent there,
  // by round-off, leaves too)
  const auto compact = [&](int count) {
    for (int a = move_kept(count); a < np; ++a) {
      if (factor_column(a)) continue;
      nn_state[nn_pidx[a]] = 2;
      int c = 0;
      for (int i = 0; i < np; ++i)
        if (i != a) nn_keep[c++] = i;
      move_kept(c);
      --a;  // (the column now at position a)
    }
  };
  // the least-squares values of the passive columns: z in nn_z
  const auto solve_passive = [&]() {
    auto z = nn_z.head(np);
    z = nn_bp.head(np);
    const auto U = nn_U.topLeftCorner(np, np).triangularView<Eigen::Upper>();
    U.transpose().solveInPlace(z);
    U.solveInPlace(z);
  };
  // the passive columns whose value z is positive are kept (nn_keep); the
  // others go to zero. Returns the first position that left, -1 when none.
  const auto keep_positive = [&](int& kept) {
    int first_out = -1;
    kept = 0;
    for (int i = 0; i < np; ++i) {
      if (nn_z[i] > 0.0) {
        nn_keep[kept++] = i;
        continue;
      }
      nn_state[nn_pidx[i]] = 0;
      if (first_out < 0) first_out = i;
    }
    return first_out;
  };
  // the start: the previous passive set, less its columns of non-positive value
  for (int i = 0; i < cone_warm && i < h; ++i) enter(nn_warm[i]);
  while (np > 0) {
    solve_passive();
    int kept = 0;
    if (keep_positive(kept) < 0) {
      for (int i = 0; i < np; ++i) nn_x[nn_pidx[i]] = nn_z[i];
      break;
    }
    for (int j = 0; j < h; ++j)
      if (nn_state[j] == 2) nn_state[j] = 0;
    compact(kept);
  }
  r = f;
  for (int i = 0; i < np; ++i) r.noalias() -= nn_x[nn_pidx[i]] * E.col(nn_pidx[i]);
  const int max_outer = 3 * h + detail::kMaxNnlsExtraIterations;
  for (int outer = 0; outer < max_outer; ++outer) {
    // the column of largest gradient E^T r among those at zero
    int best = -1;
    double best_w = detail::kCertifyTolerance * fenter;
    auto w_all = nn_w.head(h);
    w_all.noalias() = E.transpose() * r;
    for (int j = 0; j < h; ++j) {
      if (nn_state[j] != 0) continue;
      const double w = w_all[j];
      if (w > best_w) {
        best_w = w;
        best = j;
      }
    }
    if (best < 0 || np >= d) break;
    if (!enter(best)) continue;
    solve_passive();
    // back along the segment to the last point with nu >= 0 while some z <= 0
    for (int inner = 0; inner < max_outer; ++inner) {
      double alpha = 1.0;
      int blocking = -1;
      for (int i = 0; i < np; ++i) {
        const int j = nn_pidx[i];
        if (nn_z[i] > 0.0) continue;
        const double a_i = nn_x[j] / (nn_x[j] - nn_z[i]);
        if (blocking < 0 || a_i < alpha) {
          alpha = a_i;
          blocking = j;
        }
      }
      if (blocking < 0) {
        for (int i = 0; i < np; ++i) nn_x[nn_pidx[i]] = nn_z[i];
        break;
      }
      int first_out = -1, kept = 0;
      for (int i = 0; i < np; ++i) {
        const int j = nn_pidx[i];
        nn_x[j] += alpha * (nn_z[i] - nn_x[j]);
        if (j == blocking || nn_x[j] <= 0.0) {
          nn_x[j] = 0.0;
          nn_state[j] = 0;
          if (first_out < 0) first_out = i;
          continue;
        }
        nn_keep[kept++] = i;
      }
      if (first_out < 0) break;
      for (int j = 0; j < h; ++j)
        if (nn_state[j] == 2) nn_state[j] = 0;  // may be independent of the smaller set
      compact(kept);
      solve_passive();
    }
    r = f;
    for (int i = 0; i < np; ++i) r.noalias() -= nn_x[nn_pidx[i]] * E.col(nn_pidx[i]);
  }
  // one correction of the semi-normal equations, kept when it keeps nu > 0
  if (np > 0) {
    auto c = nn_z.head(np);
    for (int i = 0; i < np; ++i) c[i] = E.col(nn_pidx[i]).dot(r);
    const auto U = nn_U.topLeftCorner(np, np).triangularView<Eigen::Upper>();
    U.transpose().solveInPlace(c);
    U.solveInPlace(c);
    bool positive = true;
    for (int i = 0; i < np; ++i) positive = positive && nn_x[nn_pidx[i]] + c[i] > 0.0;
    if (positive) {
      for (int i = 0; i < np; ++i) nn_x[nn_pidx[i]] += c[i];
      r = f;
      for (int i = 0; i < np; ++i) r.noalias() -= nn_x[nn_pidx[i]] * E.col(nn_pidx[i]);
    }
  }
  cone_warm = 0;
  for (int i = 0; i < np; ++i)
    if (nn_x[nn_pidx[i]] > 0.0) nn_warm[cone_warm++] = nn_pidx[i];
  return r.lpNorm<Eigen::Infinity>() <= detail::kCertifyTolerance * fscale * detail::kNnlsResidualFactor ? np : -1;
}

}  // namespace safewalk::solver
