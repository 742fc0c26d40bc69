// Allocation-free dense Householder QR helpers working in place on blocks of
// preallocated buffers (internal to safewalk::solver).
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace safewalk::solver::detail {

using MatRef = Eigen::Ref<Eigen::MatrixXd>;
using VecRef = Eigen::Ref<Eigen::VectorXd>;
using IdxRef = Eigen::Ref<Eigen::VectorXi>;

/// Householder QR with column pivoting of A (m x c), in place: A P = Q R;
/// the pivot is the column of largest remaining norm (rank-revealing).
/// Columns whose original index is < group_end are pivoted first (all of
/// them, until the remaining ones are dependent), then the others, so that
/// the first group is preferred when choosing an independent subset.
/// A column is dependent when its remaining norm is <= rel_tol times its
/// original norm or <= abs_tol. With pivot == false the columns are taken in
/// order (no rank decision). Returns the rank r; perm[i] is the original
/// column at position i; tau[0..r) are the reflector coefficients; the
/// essential parts are stored below the diagonal. norm2 and orig2 need c
/// entries, work max(c, 2c) entries (2c when pivoting).
/// ref2 (c entries, optional): the squared norms the rank test is relative
/// to, when A's columns are parts of longer vectors (the rows of a level
/// projected on the null space of earlier rows: a row that lies in their
/// span is dependent however small its projection).
/// group_end2 (optional): a third group, the columns of original index >=
/// group_end2, pivoted after the second.
inline int householder_qr(MatRef A, int group_end, double rel_tol, double abs_tol, bool pivot,
                          VecRef tau, IdxRef perm, VecRef norm2, VecRef orig2, double* work,
                          const double* ref2_in = nullptr, int group_end2 = -1) {
  const int m = static_cast<int>(A.rows());
  const int c = static_cast<int>(A.cols());
  for (int j = 0; j < c; ++j) {
    perm[j] = j;
    norm2[j] = A.col(j).squaredNorm();
    orig2[j] = ref2_in != nullptr ? ref2_in[j] : norm2[j];
  }
  const double rel2 = rel_tol * rel_tol;
  const double abs2 = abs_tol * abs_tol;
  int rank = 0;
  const int kmax = std::min(m, c);
  const int g2 = group_end2 < 0 ? c : group_end2;
  const auto group_of = [&](int original) { return original < group_end ? 0 : original < g2 ? 1 : 2; };
  for (int group = 0; group < 3 && rank < kmax; ++group) {
    while (rank < kmax) {
      int best = -1;
      if (pivot) {
        // The largest remaining norm (Businger-Golub), which makes the QR
        // rank-revealing. Choosing the largest norm *relative to the
        // column's original one* (as before) is not: every column starts at
        // 1, so a column of norm 6e-9 was taken first, and a 4 x 22 block
        // with singular values 0.08, 0.08, 4e-17, 5e-20 got rank 3 and R
        // diagonal 6e-9, 0.08, 5e-10: a step of 9e15 (a Hierarchy 4 period
        // of the planner's benchmark that cycled to the change limit).
        double best_norm = -1.0;
        for (int j = rank; j < c; ++j) {
          const bool in_group = group_of(perm[j]) == group;
          if (!in_group || orig2[j] <= 0.0) continue;
          if (norm2[j] <= abs2 || norm2[j] <= rel2 * orig2[j]) continue;
          if (norm2[j] > best_norm) {
            best_norm = norm2[j];
            best = j;
          }
        }
        if (best < 0) break;
      } else {
        best = rank;
      }
      if (best != rank) {
        A.col(best).swap(A.col(rank));
        std::swap(norm2[best], norm2[rank]);
        std::swap(orig2[best], orig2[rank]);
        std::swap(perm[best], perm[rank]);
        if (rank > 0) std::swap(work[c + best], work[c + rank]);
      }
      double beta = 0.0;
      A.col(rank).tail(m - rank).makeHouseholderInPlace(tau[rank], beta);
      A(rank, rank) = beta;
      if (rank + 1 < c) {
        A.block(rank, rank + 1, m - rank, c - rank - 1)
            .applyHouseholderOnTheLeft(A.col(rank).tail(m - rank - 1), tau[rank], work);
      }
      ++rank;
      if (pivot) {
        // Downdate the remaining norms (O(c) instead of O(m c)); recompute a
        // norm exactly once it has lost six digits since its last exact
        // value (kept in ref2 = work[c..2c)), so that the rank decisions at
        // rel_tol ~ 1e-10 see an accurate value.
        double* ref2 = work + c;
        if (rank == 1)
          for (int j = 0; j < c; ++j) ref2[j] = norm2[j];  // (= orig2 unless ref2_in is given)
        for (int j = rank; j < c; ++j) {
          const double a = A(rank - 1, j);
          norm2[j] -= a * a;
          if (norm2[j] <= 1e-6 * ref2[j]) {
            norm2[j] = A.col(j).tail(m - rank).squaredNorm();
            ref2[j] = norm2[j];
          }
        }
      }
    }
    if (!pivot) break;
  }
  return rank;
}

/// v[0, len) <- (I - tau e e^T) v, e = [1; ess[0, len - 1)]: one reflector
/// of householder_qr applied to one vector, without the expression
/// machinery of Eigen's applyHouseholderOnTheLeft (the cone test applies
/// thousands of them to vectors of a few dozen entries).
inline void reflect(const double* ess, double tau, double* v, int len) {
  if (len <= 0 || tau == 0.0) return;
  double s = v[0];
  for (int i = 1; i < len; ++i) s += ess[i - 1] * v[i];
  s *= tau;
  v[0] -= s;
  for (int i = 1; i < len; ++i) v[i] -= s * ess[i - 1];
}

/// v <- Q^T v with the first r reflectors of A (from householder_qr), by reflect().
inline void reflect_qt(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& tau,
                       int r, double* v) {
  const int m = static_cast<int>(A.rows());
  const double* a = A.data();
  const Eigen::Index ld = A.outerStride();
  for (int k = 0; k < r; ++k) reflect(a + k * ld + k + 1, tau[k], v + k, m - k);
}

/// v <- Q^T v with the first r reflectors stored in A (from householder_qr).
inline void apply_qt(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& tau,
                     int r, VecRef v, double* work) {
  const int m = static_cast<int>(A.rows());
  for (int k = 0; k < r; ++k)
    v.tail(m - k).applyHouseholderOnTheLeft(A.col(k).tail(m - k - 1), tau[k], work);
}

/// v <- Q v.
inline void apply_q(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& tau,
                    int r, VecRef v, double* work) {
  const int m = static_cast<int>(A.rows());
  for (int k = r - 1; k >= 0; --k)
    v.tail(m - k).applyHouseholderOnTheLeft(A.col(k).tail(m - k - 1), tau[k], work);
}

/// Z <- last m - r columns of Q (an orthonormal basis of the null space of
/// the first r pivoted columns' transposes). Z must be m x (m - r).
inline void form_null_basis(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& tau,
                            int r, MatRef Z, double* work) {
  const int m = static_cast<int>(A.rows());
  Z.setZero();
  for (int j = 0; j < m - r; ++j) Z(r + j, j) = 1.0;
  for (int k = r - 1; k >= 0; --k)
    Z.bottomRows(m - k).applyHouseholderOnTheLeft(A.col(k).tail(m - k - 1), tau[k], work);
}

/// Solves R^T u = b for the leading r x r upper-triangular R of A (in place on b).
inline void solve_rt(const Eigen::Ref<const Eigen::MatrixXd>& A, int r, double* b) {
  for (int i = 0; i < r; ++i) {
    double s = b[i];
    for (int j = 0; j < i; ++j) s -= A(j, i) * b[j];
    b[i] = s / A(i, i);
  }
}

/// Solves R u = b for the leading r x r upper-triangular R of A (in place on b).
inline void solve_r(const Eigen::Ref<const Eigen::MatrixXd>& A, int r, double* b) {
  for (int i = r - 1; i >= 0; --i) {
    double s = b[i];
    for (int j = i + 1; j < r; ++j) s -= A(i, j) * b[j];
    b[i] = s / A(i, i);
  }
}

}  // namespace safewalk::solver::detail
