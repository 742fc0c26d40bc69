// The pivoted Householder QR of the solver's least-squares steps
// (server/solver/src/dense_qr.hpp) must be rank-revealing: on matrices of
// known numerical rank whose columns have very different norms (the null-space
// coordinates A_S Z of a level whose rows nearly lie in the span of W), it
// finds that rank, and its pivots are as large as the singular values they
// stand for. Choosing pivots by norm relative to the column's original norm
// did neither (a planner period then took a step of 9e15 and cycled).
#include "dense_qr.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// q x d with the singular values sigma (min(q, d) of them): U diag(sigma) V^T
// with random orthonormal U (q x r) and V (d x r).
MatrixXd with_singular_values(int q, int d, const VectorXd& sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  const int r = static_cast<int>(sigma.size());
  const MatrixXd U = Eigen::HouseholderQR<MatrixXd>(MatrixXd::NullaryExpr(q, q, [&] { return g(rng); }))
                         .householderQ() * MatrixXd::Identity(q, r);
  const MatrixXd V = Eigen::HouseholderQR<MatrixXd>(MatrixXd::NullaryExpr(d, d, [&] { return g(rng); }))
                         .householderQ() * MatrixXd::Identity(d, r);
  return U * sigma.asDiagonal() * V.transpose();
}

struct Qr {
  int rank;
  MatrixXd R;
};

Qr pivoted_qr(MatrixXd A, double rel_tol, double abs_tol) {
  const int c = static_cast<int>(A.cols());
  VectorXd tau(c + 1), norm2(c + 1), orig2(c + 1), work(2 * c + 2);
  Eigen::VectorXi perm(c + 1);
  const int r = safewalk::solver::detail::householder_qr(A, c, rel_tol, abs_tol, true, tau.head(c), perm.head(c),
                                                         norm2.head(c), orig2.head(c), work.data());
  return {r, A};
}

TEST(DenseQr, PivotedQrFindsTheNumericalRankWhateverTheColumnNorms) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> expo(-9.0, 0.0);
  int cases = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int q = 3 + trial % 4, d = 10 + trial % 13;
    VectorXd sigma = VectorXd::Zero(std::min(q, d));
    sigma[0] = sigma[1] = 0.08;  // numerical rank 2, the rest round-off
    for (int i = 2; i < sigma.size(); ++i) sigma[i] = 1e-17 * std::pow(10.0, -i);
    MatrixXd M = with_singular_values(q, d, sigma, rng);
    // The first columns tiny (they are taken first when every column
    // starts at relative norm 1), the others of any norm down to 1e-9.
    for (int j = 0; j < d; ++j) M.col(j) *= j < 2 ? 1e-7 : std::pow(10.0, expo(rng));
    const Eigen::JacobiSVD<MatrixXd> svd(M);
    const VectorXd s = svd.singularValues();
    const double abs_tol = 1e-10 * M.colwise().norm().maxCoeff();
    int expected = 0;
    while (expected < s.size() && s[expected] > 1e3 * abs_tol) ++expected;
    if (expected < s.size() && s[expected] > 1e-3 * abs_tol) continue;  // no clear gap: not a rank test
    ++cases;
    const Qr f = pivoted_qr(M, 1e-10, abs_tol);
    EXPECT_EQ(f.rank, expected) << "trial " << trial << ": singular values " << s.transpose();
    for (int k = 0; k < std::min(f.rank, expected); ++k)
      EXPECT_GE(std::abs(f.R(k, k)), 1e-3 * s[k]) << "trial " << trial << " pivot " << k;
  }
  EXPECT_GT(cases, 150);
}

TEST(DenseQr, FullRankColumnsOfDifferentNormsKeepFullRank) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const int q = 8, d = 5;
    MatrixXd M = with_singular_values(q, d, VectorXd::LinSpaced(d, 1.0, 0.5), rng);
    for (int j = 0; j < d; ++j) M.col(j) *= std::pow(10.0, -j);  // 1 .. 1e-4, all far above the tolerances
    const Qr f = pivoted_qr(M, 1e-10, 1e-10 * M.colwise().norm().maxCoeff());
    EXPECT_EQ(f.rank, d) << "trial " << trial;
  }
}

}  // namespace
