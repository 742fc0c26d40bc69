// Level-by-level optimality of a lexicographic answer against cold cascades
// (the tests of test_solver_optimal_levels*): every level's objective
// (||v_k||^2 plus its simple bounds' violations, recomputed from the data
// and x) compared lexicographically with the reference's; the first level
// where they differ by more than the tolerance must not be one where the
// answer is above the reference.
#pragma once

#include "safewalk/solver/lexls.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace safewalk::solver::testing {

/// A level's objective may exceed the reference's by this fraction: two cold
/// cascades (CascadeSolver, LexLsSolver without the phase) differ by up to
/// 2.4e-9 of a deep level's objective on the hierarchy of time (the earlier
/// levels' optima within their tolerances move the later levels').
inline constexpr double kLevelRelative = 1e-8;
/// Plus this times the problem's scale squared (the round-off of levels at 0).
inline constexpr double kLevelAbsolute = 1e-16;

// ||A x - clamp(A x, lb, ub)||^2 + ||x - clamp(x, x_lb, x_ub)||^2 per level.
inline std::vector<double> level_objectives(const Problem& pb, const Eigen::VectorXd& x) {
  std::vector<double> f;
  for (const Level& L : pb.levels) {
    double s = 0.0;
    const Eigen::VectorXd ax = L.A * x;
    for (int r = 0; r < ax.size(); ++r) {
      const double v = ax[r] - std::clamp(ax[r], L.lb[r], L.ub[r]);
      s += v * v;
    }
    for (int j = 0; j < L.x_lb.size(); ++j) {
      const double v = x[j] - std::clamp(x[j], L.x_lb[j], L.x_ub[j]);
      s += v * v;
    }
    f.push_back(s);
  }
  return f;
}

// The comparison of one answer with the reference.
struct Comparison {
  int level = -1;       // first level apart, -1 when none
  bool above = false;   // the answer's objective is above the reference's there
  double excess = 0.0;  // (f - f_ref) / (f_ref + floor) there
};

inline Comparison compare(const std::vector<double>& f, const std::vector<double>& ref, double scale) {
  const double floor = kLevelAbsolute * scale * scale;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double d = f[k] - ref[k];
    if (std::abs(d) <= kLevelRelative * ref[k] + floor) continue;
    return {static_cast<int>(k), d > 0.0, d / (ref[k] + floor)};
  }
  return {};
}

// Counts of a family's comparisons.
struct Tally {
  int answers = 0, above = 0, below = 0;
  double worst = 0.0;  // largest excess of an answer above the reference
  void add(const Comparison& c) {
    ++answers;
    if (c.level < 0) return;
    if (c.above) {
      ++above;
      worst = std::max(worst, c.excess);
    } else {
      ++below;
    }
  }
};

// The reference objectives: the lexicographically smaller of two cold
// cascades that finish (CascadeSolver, and LexLsSolver without the
// identification phase: the active-set cascade alone); empty when neither does.
inline std::vector<double> reference(const Problem& pb, double scale) {
  CascadeSolver cascade;
  Settings alone;
  alone.identification_weight = 0.0;
  LexLsSolver lexls(alone);
  std::vector<double> best;
  for (const Result* r : {&cascade.solve(pb), &lexls.solve(pb)}) {
    if (r->info.status != Status::Solved) continue;
    const std::vector<double> f = level_objectives(pb, r->x);
    if (best.empty() || (compare(f, best, scale).level >= 0 && !compare(f, best, scale).above)) best = f;
  }
  return best;
}

}  // namespace safewalk::solver::testing
