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
//     of one foot), kept where its least-squares values are positive, and a
//     column that leaves refactorizes only the passive columns after it.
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

// min ||E nu - f||, nu >= 0 (Lawson-Hanson; E is d x h): the passive
// columns are an unpivoted QR in Z (one reflector per column, in the order
// of nn_pidx), extended by one reflector per column that enters; when
// columns leave, the passive columns from the first one that left are
// factorized again (the reflectors before it stay). It starts from the
// previous cone test's passive set (nn_warm, cone_warm columns; every one
// is still a column of E), less the columns whose least-squares values are
// not positive. nu into nn_x, the passive set into nn_warm. Returns how many
// are passive, -1 when the residual is not small (the caller's stationarity
// test decides with the full rows; this is its search).
int LexLsSolver::Impl::nnls(const Eigen::Ref<const Eigen::MatrixXd>& E, const Eigen::Ref<const Eigen::VectorXd>& f,
                            int h) {
  const int d = static_cast<int>(E.rows());
  for (int j = 0; j < h; ++j) {
    nn_x[j] = 0.0;
    nn_state[j] = 0;  // 0: at zero, 1: passive, 2: dependent on the passive ones
  }
  const double fscale = 1.0 + f.lpNorm<Eigen::Infinity>();
  auto r = nn_r.head(d);
  int np = 0;
  // column j of E as the passive column at position np, unless it depends
  // on the ones before it (then it is marked dependent)
  const auto enter = [&](int j) {
    auto col = Z.col(np).head(d);
    col = E.col(j);
    for (int i = 0; i < np; ++i) detail::reflect(&Z(i + 1, i), tauT[i], col.data() + i, d - i);
    if (col.tail(d - np).norm() <= settings.rank_tolerance * E.col(j).norm()) {
      nn_state[j] = 2;
      return false;
    }
    double beta = 0.0;
    col.tail(d - np).makeHouseholderInPlace(tauT[np], beta);
    Z(np, np) = beta;
    nn_pidx[np++] = j;
    nn_state[j] = 1;
    return true;
  };
  // the passive columns nn_pidx[from, count) entered again after the ones before from
  const auto refactor_from = [&](int from, int count) {
    np = from;
    for (int i = from; i < count && np < d; ++i) enter(nn_pidx[i]);
  };
  // the least-squares values of the passive columns: z in nn_z
  const auto solve_passive = [&]() {
    auto q = nn_q.head(d);
    q = f;
    detail::reflect_qt(Z.block(0, 0, d, np), tauT, np, q.data());
    detail::solve_r(Z.block(0, 0, d, np), np, q.data());
    for (int i = 0; i < np; ++i) nn_z[i] = q[i];
  };
  // the start: the previous passive set, less its columns of non-positive value
  for (int i = 0; i < cone_warm && i < h; ++i) nn_pidx[i] = nn_warm[i];
  refactor_from(0, std::min(cone_warm, h));
  while (np > 0) {
    solve_passive();
    int first_out = -1, kept = 0;
    for (int i = 0; i < np; ++i) {
      const int j = nn_pidx[i];
      if (nn_z[i] > 0.0) {
        nn_pidx[kept++] = j;
        continue;
      }
      nn_state[j] = 0;
      if (first_out < 0) first_out = i;
    }
    if (first_out < 0) {
      for (int i = 0; i < np; ++i) nn_x[nn_pidx[i]] = nn_z[i];
      break;
    }
    for (int j = 0; j < h; ++j)
      if (nn_state[j] == 2) nn_state[j] = 0;
    refactor_from(first_out, kept);
  }
  r = f;
  for (int i = 0; i < np; ++i) r.noalias() -= nn_x[nn_pidx[i]] * E.col(nn_pidx[i]);
  const int max_outer = 3 * h + detail::kMaxNnlsExtraIterations;
  for (int outer = 0; outer < max_outer; ++outer) {
    // the column of largest gradient E^T r among those at zero
    int best = -1;
    double best_w = detail::kCertifyTolerance * fscale;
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
        nn_pidx[kept++] = j;
      }
      if (first_out < 0) break;
      for (int j = 0; j < h; ++j)
        if (nn_state[j] == 2) nn_state[j] = 0;  // may be independent of the smaller set
      refactor_from(first_out, kept);
      solve_passive();
    }
    r = f;
    for (int i = 0; i < np; ++i) r.noalias() -= nn_x[nn_pidx[i]] * E.col(nn_pidx[i]);
  }
  cone_warm = 0;
  for (int i = 0; i < np; ++i)
    if (nn_x[nn_pidx[i]] > 0.0) nn_warm[cone_warm++] = nn_pidx[i];
  return r.lpNorm<Eigen::Infinity>() <= detail::kCertifyTolerance * fscale * detail::kNnlsResidualFactor ? np : -1;
}

}  // namespace safewalk::solver
