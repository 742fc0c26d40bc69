// The dense least-squares solves of a step, in the Workspace's buffers:
// the fast path of a level without W (s_solve, on S's updated QR), the
// complete orthogonal decomposition (cod_solve), the one-time reduction of an
// all-equality level (reduce_equalities), an in-place Cholesky factorization
// and a condition estimate.
#include "lexls_impl.hpp"

#include "dense_qr.hpp"

#include <algorithm>

namespace safewalk::solver {

// Estimate of ||R|| ||R^-1|| for the leading r x r upper-triangular R of A
// (LINPACK: R^T u = e with the signs of e chosen to make u grow, then R v = u;
// O(r^2); uses resS). An unpivoted QR hides ill-conditioning in its diagonal.
double LexLsSolver::Impl::condition_estimate(const Eigen::Ref<const Eigen::MatrixXd>& R, int r) {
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
  return rmax * resS.head(r).norm() / std::max(unorm, detail::kTinyNorm);
}

// Minimum-norm least-squares solution delta of A_S delta = t at a level
// without W (Z = I), from the updated QR of the independent rows I of S
// (A_I^T = Q1 R), kept from iteration to iteration of the level. A row d
// that depends on them (a_d = A_I^T b_d, b_d = R^-1 Q1^T a_d) enters through
// y = A_I delta: minimize ||y - t_I||^2 + sum_d (b_d . y - t_d)^2, solved as
// y = t_I + B w with w from a stacked least-squares problem in nd unknowns,
// then delta = Q1 R^-T y. The rows of S are the columns of AST, the targets
// t. Returns false (the caller's pivoted factorization is used) when R is
// too ill-conditioned for B.
bool LexLsSolver::Impl::s_solve(int k, int q) {
  s_sync(k, q);
  const int r = sqr.size();
  int nd = 0;
  for (int i = 0; i < q; ++i)
    if (sdep[sidx[i]]) didx[nd++] = sidx[i];
  for (int j = 0; j < r; ++j) y[j] = t[sord[sqr.id(j)]];
  // R must be well conditioned: for B = R^-1 Q1^T A_D to be accurate, and
  // because the pivoted path cuts directions below rank_tolerance times
  // the largest row (a threshold this row-by-row factorization does not
  // apply). Its diagonal does not tell (an unpivoted QR hides
  // ill-conditioning), so ||R^-1|| is estimated. Too large: the pivoted
  // path takes this iteration (kMaxFastPathCondition).
  if (r > 0 && !(condition_estimate(sqr.R(), r) <= detail::kMaxFastPathCondition)) return false;
  if (nd > 0 && r > 0) {
    if (nd > n) return false;
    s_correct_dependent(q, r, nd);
  }
  detail::solve_rt(sqr.R(), r, y.data());
  if (r > 0)
    delta.head(n).noalias() = sqr.Q().leftCols(r) * y.head(r);
  else
    delta.head(n).setZero();
  return true;
}

// y = t_I + B w for the nd dependent rows didx of S, w = argmin ||B w + t_I||^2
// + ||w - t_D||^2 (a stacked least-squares problem whose singular values are >= 1).
void LexLsSolver::Impl::s_correct_dependent(int q, int r, int nd) {
  const auto ASt = AST.block(0, 0, n, q);
  const auto Q1 = sqr.Q().leftCols(r);
  auto Bd = B.block(0, 0, r, nd);
  for (int j = 0; j < nd; ++j) {
    Bd.col(j).noalias() = Q1.transpose() * ASt.col(sord[didx[j]]);
    detail::solve_r(sqr.R(), r, Bd.col(j).data());
  }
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

// Minimum-norm least-squares solution delta (d entries) of M delta = t, M
// the leading qm x d block of M and t the first qm entries of t (both
// overwritten): column-pivoted QR (rank threshold rank_tolerance relative to
// the columns, abs_tol absolute) + a second orthogonal stage when rank
// deficient (complete orthogonal decomposition).
void LexLsSolver::Impl::cod_solve(int qm, int d, double abs_tol) {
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

// The q0 (>= n) equalities of level k, reduced by a Householder QR: R in the
// upper triangle of SR's first n rows, Q^T b in cS (its first n entries
// are c_1 of ||A x - b||^2 = ||R x - c_1||^2 + ||c_2||^2).
void LexLsSolver::Impl::reduce_equalities(int k, int q0) {
  auto Sq = SR.block(0, 0, q0, n);
  int i = 0;
  for (int gi = offset[k]; gi < offset[k + 1]; ++gi) {
    if (state[gi] == RowState::Free || lo[gi] != hi[gi]) continue;
    load_row(gi, tmp.data());
    Sq.row(i) = tmp.head(n).transpose();
    cS[i] = lo[gi];
    ++i;
  }
  detail::householder_qr(Sq, 0, 0.0, 0.0, false, tauS.head(n), permS.head(n), norm2.head(n), orig2.head(n),
                         work.data());
  detail::apply_qt(Sq, tauS.head(n), n, cS.head(q0), work.data());
}

// In place: the lower triangle of H becomes its Cholesky factor L (H = L L^T),
// column by column (left-looking, one matrix-vector product per column).
bool LexLsSolver::Impl::cholesky_in_place(Eigen::Ref<Eigen::MatrixXd> Hm) {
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

}  // namespace safewalk::solver
