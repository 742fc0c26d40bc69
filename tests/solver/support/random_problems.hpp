// Seeded random lexicographic problems for the solver tests: mixes of
// equalities and inequalities, feasible and infeasible levels, rank-deficient
// and duplicated rows, free rows, empty levels, simple bounds, n = 0.
#pragma once

#include "safewalk/solver/lexls.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>

namespace safewalk::solver::testing {

struct RandomProblemOptions {
  int min_variables = -1;  ///< >= 0: n uniform in [min_variables, max_variables]
  int max_variables = 80;
  int max_levels = 8;
  int max_rows_per_level = 24;
};

inline Problem random_problem(unsigned seed, const RandomProblemOptions& opt = {}) {
  std::mt19937 rng(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  std::normal_distribution<double> gauss(0.0, 1.0);

  Problem pb;
  // Mostly small problems, some large, some n = 0.
  const int kind = pick(0, 9);
  int n = 0;
  if (opt.min_variables >= 0)
    n = pick(opt.min_variables, opt.max_variables);
  else
    n = kind == 0 ? 0 : kind <= 5 ? pick(1, 12) : kind <= 8 ? pick(10, 40) : pick(40, opt.max_variables);
  pb.num_variables = n;
  const int P = pick(1, opt.max_levels);
  Eigen::VectorXd x_feas(n);
  for (int j = 0; j < n; ++j) x_feas[j] = gauss(rng);
  std::vector<Eigen::VectorXd> previous_rows;

  for (int k = 0; k < P; ++k) {
    Level L;
    int m = pick(0, 5) == 0 ? 0 : pick(1, std::min(opt.max_rows_per_level, std::max(2, n / 2 + 4)));
    L.A.resize(m, n);
    L.lb.resize(m);
    L.ub.resize(m);
    const bool feasible = pick(0, 2) != 0;
    const bool rank_deficient = n > 1 && m > 2 && pick(0, 3) == 0;
    if (rank_deficient) {
      const int r = pick(1, std::min(m, n) - 1);
      Eigen::MatrixXd U(m, r), V(r, n);
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < r; ++j) U(i, j) = gauss(rng);
      for (int i = 0; i < r; ++i)
        for (int j = 0; j < n; ++j) V(i, j) = gauss(rng);
      L.A = U * V / std::sqrt(double(r));
    } else {
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) L.A(i, j) = gauss(rng);
    }
    for (int i = 0; i < m; ++i) {
      // Duplicated rows (from this or an earlier level), sometimes scaled.
      if (i > 0 && pick(0, 7) == 0) L.A.row(i) = L.A.row(pick(0, i - 1)) * (pick(0, 1) ? 1.0 : -2.0);
      else if (!previous_rows.empty() && pick(0, 9) == 0)
        L.A.row(i) = previous_rows[pick(0, int(previous_rows.size()) - 1)].transpose();
      const double ax = n > 0 ? L.A.row(i).dot(x_feas) : 0.0;
      const double shift = feasible ? 0.0 : uni(-2.0, 2.0);
      const int type = pick(0, 9);
      if (type <= 2) {  // equality
        L.lb[i] = L.ub[i] = ax + shift;
      } else if (type <= 5) {  // two-sided
        const double a = ax + shift - uni(0.0, 1.0), b = ax + shift + uni(0.0, 1.0);
        L.lb[i] = a;
        L.ub[i] = b;
      } else if (type <= 7) {  // one-sided
        if (pick(0, 1)) {
          L.lb[i] = -kInfinity;
          L.ub[i] = ax + shift + uni(-0.5, 1.0) * (feasible ? 0.0 : 1.0) + (feasible ? uni(0.0, 0.5) : 0.0);
        } else {
          L.lb[i] = ax + shift - (feasible ? uni(0.0, 0.5) : uni(-0.5, 1.0));
          L.ub[i] = kInfinity;
        }
      } else if (type == 8) {  // free row
        L.lb[i] = -kInfinity;
        L.ub[i] = kInfinity;
      } else {  // tight one-sided pair through the feasible point
        L.lb[i] = ax + shift;
        L.ub[i] = ax + shift + (pick(0, 1) ? 0.0 : uni(0.0, 1e-3));
      }
      previous_rows.push_back(L.A.row(i).transpose());
    }
    if (n > 0 && pick(0, 6) == 0) {
      L.x_lb.resize(n);
      L.x_ub.resize(n);
      for (int j = 0; j < n; ++j) {
        const double c = feasible ? x_feas[j] : x_feas[j] + uni(-1.0, 1.0);
        L.x_lb[j] = pick(0, 3) == 0 ? -kInfinity : c - uni(0.0, 1.0);
        L.x_ub[j] = pick(0, 3) == 0 ? kInfinity : c + uni(0.0, 1.0);
      }
    }
    pb.levels.push_back(std::move(L));
  }
  return pb;
}

/// Appends to pb an objective level of at least n equalities (sometimes
/// rank-deficient), for half of the draws with one- and two-sided rows as
/// well (the planner's comfort rows).
inline void append_objective(Problem& pb, std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = pb.num_variables;
  const int m = n + std::uniform_int_distribution<int>(0, 10)(rng);
  Level obj;
  obj.A.resize(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) obj.A(i, j) = gauss(rng);
  if (n > 2 && std::uniform_int_distribution<int>(0, 4)(rng) == 0) obj.A.col(n - 1) = obj.A.col(0);  // singular objective
  obj.lb.resize(m);
  for (int i = 0; i < m; ++i) obj.lb[i] = gauss(rng);
  obj.ub = obj.lb;
  const int extra = std::uniform_int_distribution<int>(0, 1)(rng) ? std::uniform_int_distribution<int>(1, 12)(rng) : 0;
  if (extra > 0) {
    obj.A.conservativeResize(m + extra, n);
    obj.lb.conservativeResize(m + extra);
    obj.ub.conservativeResize(m + extra);
    for (int i = m; i < m + extra; ++i) {
      for (int j = 0; j < n; ++j) obj.A(i, j) = gauss(rng);
      const int type = std::uniform_int_distribution<int>(0, 2)(rng);
      const double c = gauss(rng);
      obj.lb[i] = type == 1 ? -kInfinity : c;
      obj.ub[i] = type == 0 ? kInfinity : c + std::abs(gauss(rng));
    }
  }
  pb.levels.push_back(std::move(obj));
}

/// A problem shaped like Hierarchy 1 (the solver's identification phase):
/// one constraint level from random_problem (equalities, inequalities,
/// infeasible, rank-deficient, duplicated rows, simple bounds), then an
/// objective (append_objective).
inline Problem random_two_level_problem(unsigned seed, const RandomProblemOptions& opt = {}) {
  RandomProblemOptions one = opt;
  one.max_levels = 1;
  one.max_rows_per_level = std::max(opt.max_rows_per_level, 60);
  Problem pb = random_problem(seed, one);
  while (pb.levels.size() > 1) pb.levels.pop_back();
  if (pb.levels.empty()) pb.levels.emplace_back();
  std::mt19937 rng(seed * 7919u + 17u);
  append_objective(pb, rng);
  return pb;
}

/// A problem shaped like the hierarchy of time: the constraint levels of
/// random_problem (feasible and infeasible, rank-deficient and duplicated
/// rows within and across levels, empty levels, simple bounds), then an
/// objective (append_objective).
inline Problem random_many_level_problem(unsigned seed, const RandomProblemOptions& opt = {}) {
  Problem pb = random_problem(seed, opt);
  std::mt19937 rng(seed * 104729u + 31u);
  append_objective(pb, rng);
  return pb;
}

/// A scale for relative comparisons: 1 + largest finite bound + largest row norm.
/// The active set with `flips` rows of random levels changed (held <-> inactive;
/// a row becomes held at its upper bound when it has one, else at its lower one).
inline ActiveSet flip_rows(const Problem& pb, ActiveSet as, int flips, std::mt19937& rng) {
  for (int f = 0; f < flips; ++f) {
    const int k = std::uniform_int_distribution<int>(0, static_cast<int>(as.rows.size()) - 1)(rng);
    if (as.rows[k].empty()) continue;
    const int r = std::uniform_int_distribution<int>(0, static_cast<int>(as.rows[k].size()) - 1)(rng);
    Bound& b = as.rows[k][r];
    b = b == Bound::Inactive ? (std::isfinite(pb.levels[k].ub[r]) ? Bound::Upper : Bound::Lower) : Bound::Inactive;
  }
  return as;
}

inline double problem_scale(const Problem& pb) {
  double s = 1.0;
  for (const Level& L : pb.levels) {
    for (int r = 0; r < L.A.rows(); ++r) {
      s = std::max(s, L.A.row(r).norm());
      if (std::isfinite(L.lb[r])) s = std::max(s, std::abs(L.lb[r]));
      if (std::isfinite(L.ub[r])) s = std::max(s, std::abs(L.ub[r]));
    }
    for (int j = 0; j < L.x_lb.size(); ++j) {
      if (std::isfinite(L.x_lb[j])) s = std::max(s, std::abs(L.x_lb[j]));
      if (std::isfinite(L.x_ub[j])) s = std::max(s, std::abs(L.x_ub[j]));
    }
  }
  return s;
}

}  // namespace safewalk::solver::testing
