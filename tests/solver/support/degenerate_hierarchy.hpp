// Degenerate hierarchies built like the hierarchy of time (test code): a
// first level of inequalities with many rows at a bound at its optimum
// (positive combinations of each other, scaled copies: more rows at a bound
// than the multipliers need), then levels whose rows demand more than the
// first level allows (each one violated, its gradient balanced by a cone of
// the first level's rows, not by a unique basis), then an objective (x near
// a random target). The demands' size sets the size of those levels'
// gradients: a collision level of the walking MPC asks for millimetres.
#pragma once

#include "safewalk/solver/lexls.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <random>
#include <vector>

namespace safewalk::solver::testing {

struct DegenerateHierarchyOptions {
  int min_variables = 6;  ///< n uniform in [min_variables, max_variables]
  int max_variables = 24;
  int demand_levels = 12;  ///< levels between the first one and the objective
  double min_demand = 0.2;  ///< how far beyond what the first level allows a demand asks, uniform in [min, max]
  double max_demand = 2.0;
};

/// The degenerate hierarchy of one seed (see the file's comment).
inline Problem degenerate_hierarchy(unsigned seed, const DegenerateHierarchyOptions& opt = {}) {
  std::mt19937 rng(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = pick(opt.min_variables, opt.max_variables);
  Problem pb;
  pb.num_variables = n;
  Eigen::VectorXd xs(n);  // a point where the first level's tight rows meet
  for (int j = 0; j < n; ++j) xs[j] = gauss(rng);
  // the first level: n / 2 base rows tight at xs, rows that are positive
  // combinations or scaled copies of them (also tight at xs), and loose rows
  const int base = std::max(2, n / 2);
  const int combos = 2 * base, loose = n;
  std::vector<Eigen::VectorXd> tight;
  for (int i = 0; i < base; ++i) {
    Eigen::VectorXd a(n);
    for (int j = 0; j < n; ++j) a[j] = gauss(rng);
    tight.push_back(a);
  }
  for (int i = 0; i < combos; ++i) {
    Eigen::VectorXd a = uni(0.5, 2.0) * tight[pick(0, base - 1)];
    if (pick(0, 1) == 0) a += uni(0.1, 1.0) * tight[pick(0, base - 1)];
    tight.push_back(a);
  }
  Level L0;
  const int m0 = static_cast<int>(tight.size()) + loose;
  L0.A.resize(m0, n);
  L0.lb.resize(m0);
  L0.ub.resize(m0);
  for (int i = 0; i < m0; ++i) {
    const bool is_tight = i < static_cast<int>(tight.size());
    Eigen::VectorXd a(n);
    if (is_tight) {
      a = tight[i];
    } else {
      for (int j = 0; j < n; ++j) a[j] = gauss(rng);
    }
    L0.A.row(i) = a.transpose();
    L0.ub[i] = a.dot(xs) + (is_tight ? 0.0 : uni(0.5, 3.0));
    L0.lb[i] = -kInfinity;
  }
  pb.levels.push_back(L0);
  // the demands: c = a positive combination of tight rows plus a free part,
  // c x >= c xs + t, which the first level does not allow
  for (int k = 0; k < opt.demand_levels; ++k) {
    Level L;
    const int m = pick(1, 2);
    L.A.resize(m, n);
    L.lb.resize(m);
    L.ub.resize(m);
    for (int i = 0; i < m; ++i) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
      const int terms = pick(2, 4);
      for (int t = 0; t < terms; ++t) c += uni(0.2, 1.0) * tight[pick(0, static_cast<int>(tight.size()) - 1)];
      for (int j = 0; j < n; ++j) c[j] += 0.3 * gauss(rng);
      L.A.row(i) = c.transpose();
      L.lb[i] = c.dot(xs) + uni(opt.min_demand, opt.max_demand);
      L.ub[i] = kInfinity;
    }
    pb.levels.push_back(L);
  }
  // the objective: x near a random target
  Level obj;
  obj.A = Eigen::MatrixXd::Identity(n, n);
  obj.lb.resize(n);
  for (int j = 0; j < n; ++j) obj.lb[j] = xs[j] + gauss(rng);
  obj.ub = obj.lb;
  pb.levels.push_back(obj);
  return pb;
}

}  // namespace safewalk::solver::testing
