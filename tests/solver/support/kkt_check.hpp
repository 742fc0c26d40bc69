// Optimality conditions of a lexicographic least-squares solution, recomputed
// from the problem data and x alone (no solver internals).
//
// For level k with violation v_k(x), x is optimal among the minimizers of the
// earlier levels iff (KKT of 5.16)
//     sum_r v_kr a_r + sum_{j<k} sum_r mu_jr a_jr = 0,
// with mu_jr free for rows of earlier levels with a nonzero violation or an
// equality, mu_jr >= 0 for rows at their upper bound, <= 0 at their lower
// bound, 0 for rows strictly inside. The multipliers are found by nonnegative
// least squares (Lawson-Hanson).
#pragma once

#include "safewalk/solver/lexls.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace safewalk::solver::testing {

/// min ||E mu - f|| s.t. mu >= 0 (Lawson-Hanson). Returns the residual norm.
inline double nnls_residual(const Eigen::MatrixXd& E, const Eigen::VectorXd& f) {
  const int c = static_cast<int>(E.cols());
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(c);
  std::vector<char> in_p(c, 0);
  const double tol = 1e-12 * (1.0 + E.lpNorm<Eigen::Infinity>()) * (1.0 + f.norm());
  for (int outer = 0; outer < 3 * c + 10; ++outer) {
    Eigen::VectorXd w = E.transpose() * (f - E * mu);
    int j = -1;
    double best = tol;
    for (int i = 0; i < c; ++i)
      if (!in_p[i] && w[i] > best) {
        best = w[i];
        j = i;
      }
    if (j < 0) break;
    in_p[j] = 1;
    for (int inner = 0; inner < 3 * c + 10; ++inner) {
      std::vector<int> idx;
      for (int i = 0; i < c; ++i)
        if (in_p[i]) idx.push_back(i);
      Eigen::MatrixXd Ep(E.rows(), idx.size());
      for (std::size_t a = 0; a < idx.size(); ++a) Ep.col(a) = E.col(idx[a]);
      Eigen::VectorXd sp = Ep.completeOrthogonalDecomposition().solve(f);
      Eigen::VectorXd s = Eigen::VectorXd::Zero(c);
      for (std::size_t a = 0; a < idx.size(); ++a) s[idx[a]] = sp[a];
      bool positive = true;
      for (int i : idx) positive = positive && s[i] > 0.0;
      if (positive) {
        mu = s;
        break;
      }
      double alpha = 1.0;
      for (int i : idx)
        if (s[i] <= 0.0) alpha = std::min(alpha, mu[i] / (mu[i] - s[i]));
      mu += alpha * (s - mu);
      for (int i : idx)
        if (mu[i] <= 1e-15) {
          in_p[i] = 0;
          mu[i] = 0.0;
        }
    }
  }
  return (E * mu - f).norm();
}

/// Largest relative stationarity residual over the levels (and the
/// regularization level when lambda > 0). active_tol: distance to a bound,
/// relative to 1 + |bound|, below which a row counts as held there.
inline double kkt_residual(const Problem& pb, const Eigen::VectorXd& x, double lambda = 0.0,
                           double active_tol = 1e-7) {
  const int n = pb.num_variables;
  if (n == 0) return 0.0;
  struct Row {
    Eigen::VectorXd a;
    double lb, ub;
  };
  std::vector<std::vector<Row>> levels;
  for (const Level& L : pb.levels) {
    std::vector<Row> rows;
    for (int r = 0; r < L.A.rows(); ++r) rows.push_back({L.A.row(r).transpose(), L.lb[r], L.ub[r]});
    for (int j = 0; j < L.x_lb.size(); ++j) rows.push_back({Eigen::VectorXd::Unit(n, j), L.x_lb[j], L.x_ub[j]});
    levels.push_back(std::move(rows));
  }
  if (lambda > 0.0) {
    std::vector<Row> rows;
    for (int j = 0; j < n; ++j) rows.push_back({lambda * Eigen::VectorXd::Unit(n, j), 0.0, 0.0});
    levels.push_back(std::move(rows));
  }
  auto viol = [&](const Row& r) {
    const double ax = r.a.dot(x);
    return ax > r.ub ? ax - r.ub : ax < r.lb ? ax - r.lb : 0.0;
  };
  double worst = 0.0;
  for (std::size_t k = 0; k < levels.size(); ++k) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    double gscale = 1.0;
    for (const Row& r : levels[k]) {
      const double v = viol(r);
      g += v * r.a;
      gscale += std::abs(v) * r.a.norm();
    }
    if (g.norm() <= 1e-12 * gscale) continue;
    std::vector<Eigen::VectorXd> cols;
    for (std::size_t j = 0; j < k; ++j)
      for (const Row& r : levels[j]) {
        if (r.a.norm() == 0.0) continue;
        const double v = viol(r), ax = r.a.dot(x);
        const double tl = active_tol * (1.0 + std::abs(std::isfinite(r.lb) ? r.lb : 0.0) + r.a.norm());
        const double tu = active_tol * (1.0 + std::abs(std::isfinite(r.ub) ? r.ub : 0.0) + r.a.norm());
        const bool at_lower = std::isfinite(r.lb) && ax <= r.lb + tl;
        const bool at_upper = std::isfinite(r.ub) && ax >= r.ub - tu;
        if (std::abs(v) > std::max(tl, tu) || r.lb == r.ub || (at_lower && at_upper)) {
          cols.push_back(r.a);
          cols.push_back(-r.a);
        } else if (at_upper) {
          cols.push_back(r.a);
        } else if (at_lower) {
          cols.push_back(-r.a);
        }
      }
    Eigen::MatrixXd E(n, cols.size());
    for (std::size_t c = 0; c < cols.size(); ++c) E.col(c) = cols[c];
    const double res = cols.empty() ? g.norm() : nnls_residual(E, -g);
    worst = std::max(worst, res / gscale);
  }
  return worst;
}

}  // namespace safewalk::solver::testing
