// An updated QR factorization of a set of vectors (internal to
// safewalk::solver): V = Q [R; 0] with Q explicit (dim x dim, orthogonal) and
// R upper triangular, one column per vector, in a chosen order. A vector is
// inserted at any position (one Householder reflection, then Givens
// rotations) or erased (Givens rotations), in O(dim^2): the working sets of
// the active-set iterations change by one row at a time, and refactorizing
// from scratch each time cost most of the solve. The last dim - r columns of
// Q span the orthogonal complement of the vectors. Buffers are sized once.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <utility>
#include <vector>

namespace safewalk::solver::detail {

class UpdatedQR {
 public:
  /// Sizes the buffers for dimensions up to max_dim and ids below max_ids.
  void reserve(int max_dim, int max_ids) {
    Q_.resize(max_dim, max_dim);
    R_.resize(max_dim, max_dim + 1);
    col_.resize(max_dim + 1);
    pos_.assign(max_ids, -1);
    work_.resize(max_dim + 1);
  }

  /// Empties the factorization for vectors of dimension dim (Q = I).
  void reset(int dim) {
    for (int j = 0; j < r_; ++j) pos_[col_[j]] = -1;
    dim_ = dim;
    r_ = 0;
    Q_.block(0, 0, dim, dim).setIdentity();
  }

  int dim() const { return dim_; }
  int size() const { return r_; }
  int id(int j) const { return col_[j]; }
  /// Column of vector id, or -1.
  int position(int id) const { return pos_[id]; }
  double diagonal(int j) const { return R_(j, j); }
  /// Q (dim x dim): its first size() columns span the vectors.
  auto Q() const { return Q_.block(0, 0, dim_, dim_); }
  /// The leading size() x size() upper-triangular R.
  const Eigen::MatrixXd& R() const { return R_; }

  /// Inserts v (dim entries) as vector id at column p (0 <= p <= size() < dim).
  /// Afterwards |diagonal(p)| is the norm of the part of v orthogonal to the
  /// vectors before it; the caller decides what depends (and erases it).
  void insert(const double* v, int id, int p) {
    const int n = dim_;
    auto u = R_.col(r_);
    u.head(n).noalias() = Q_.block(0, 0, n, n).transpose() * Eigen::Map<const Eigen::VectorXd>(v, n);
    if (r_ + 1 < n) {
      double tau = 0.0, beta = 0.0;
      auto tail = u.segment(r_, n - r_);
      tail.makeHouseholderInPlace(tau, beta);
      Q_.block(0, r_, n, n - r_).applyHouseholderOnTheRight(tail.tail(n - r_ - 1), tau, work_.data());
      tail.setZero();
      tail[0] = beta;
    }
    col_[r_] = id;
    pos_[id] = r_;
    ++r_;
    for (int j = r_ - 1; j > p; --j) {  // move it to p
      R_.col(j).head(r_).swap(R_.col(j - 1).head(r_));
      std::swap(col_[j], col_[j - 1]);
      pos_[col_[j]] = j;
      pos_[col_[j - 1]] = j - 1;
    }
    for (int i = r_ - 2; i >= p; --i) rotate(i, p, p);
  }

  /// Erases column p; the columns after it move one to the left.
  void erase(int p) {
    pos_[col_[p]] = -1;
    for (int j = p; j + 1 < r_; ++j) {
      R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
      col_[j] = col_[j + 1];
      pos_[col_[j]] = j;
    }
    --r_;
    for (int j = p; j < r_; ++j) rotate(j, j, j);
    R_.col(r_).head(r_ + 1).setZero();
  }

 private:
  // Rotation of rows (i, i+1) of R (columns from c0) and of columns (i, i+1)
  // of Q that zeroes R(i + 1, col).
  void rotate(int i, int col, int c0) {
    const double a = R_(i, col), b = R_(i + 1, col);
    if (b == 0.0) return;
    const double h = std::hypot(a, b), c = a / h, s = b / h;
    for (int j = c0; j < r_; ++j) {
      const double x = R_(i, j), y = R_(i + 1, j);
      R_(i, j) = c * x + s * y;
      R_(i + 1, j) = -s * x + c * y;
    }
    R_(i + 1, col) = 0.0;
    for (int k = 0; k < dim_; ++k) {
      const double x = Q_(k, i), y = Q_(k, i + 1);
      Q_(k, i) = c * x + s * y;
      Q_(k, i + 1) = -s * x + c * y;
    }
  }

  Eigen::MatrixXd Q_, R_;
  std::vector<int> col_, pos_;
  Eigen::VectorXd work_;
  int dim_ = 0, r_ = 0;
};

}  // namespace safewalk::solver::detail
