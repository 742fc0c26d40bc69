// Shared pieces of safewalk::solver: status names, settings and input checks,
// evaluation of a point.
#include "safewalk/solver/lexls.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace safewalk::solver {

const char* to_string(Status status) {
  switch (status) {
    case Status::NotRun: return "not_run";
    case Status::Solved: return "solved";
    case Status::MaxIterations: return "max_iterations";
    case Status::TimeLimit: return "time_limit";
    case Status::NumericalError: return "numerical_error";
    case Status::InvalidInput: return "invalid_input";
  }
  return "unknown";
}

namespace {

std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

std::string where(int level, const char* what, int index) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "level %d %s %d: ", level, what, index);
  return buf;
}

// Empty when lb <= ub are usable bounds, else the reason.
std::string check_bounds(double lb, double ub, const char* lname, const char* uname) {
  if (std::isnan(lb)) return std::string(lname) + " is NaN";
  if (std::isnan(ub)) return std::string(uname) + " is NaN";
  if (lb == kInfinity) return std::string(lname) + " is +inf";
  if (ub == -kInfinity) return std::string(uname) + " is -inf";
  if (lb > ub) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s (%.17g) > %s (%.17g)", lname, lb, uname, ub);
    return buf;
  }
  return {};
}

// Whether every entry of A is finite, as one vectorized sum: a * 0 is 0 for
// a finite a and NaN for an infinite or NaN one, and a NaN term makes the
// sum NaN (Eigen's allFinite is an element-by-element test, some 7
// instructions an entry, on every row of every solve).
bool all_finite(const Eigen::MatrixXd& A) { return A.size() == 0 || (A.array() * 0.0).sum() == 0.0; }

}  // namespace

std::string Settings::validate() const {
  auto positive_finite = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive_finite(feasibility_tolerance))
    return format("feasibility_tolerance (%g) must be finite and > 0", feasibility_tolerance);
  if (!positive_finite(dual_tolerance))
    return format("dual_tolerance (%g) must be finite and > 0", dual_tolerance);
  if (!positive_finite(rank_tolerance) || rank_tolerance >= 1.0)
    return format("rank_tolerance (%g) must be in (0, 1)", rank_tolerance);
  if (max_iterations < 1) return format("max_iterations (%g) must be >= 1", max_iterations);
  if (max_active_set_changes < 0)
    return format("max_active_set_changes (%g) must be >= 0", max_active_set_changes);
  if (!std::isfinite(time_limit) || time_limit < 0.0)
    return format("time_limit (%g) must be finite and >= 0 (0 = none)", time_limit);
  if (!std::isfinite(regularization) || regularization < 0.0)
    return format("regularization (%g) must be finite and >= 0", regularization);
  if (!std::isfinite(identification_weight) || identification_weight < 0.0 || identification_weight >= 1.0)
    return format("identification_weight (%g) must be in [0, 1) (0 = off)", identification_weight);
  if (identification_levels < 2)
    return format("identification_levels (%g) must be >= 2", identification_levels);
  return {};
}

std::string check_problem(const Problem& problem) {
  const int n = problem.num_variables;
  if (n < 0) return format("num_variables (%g) < 0", n);
  for (int i = 0; i < static_cast<int>(problem.levels.size()); ++i) {
    const Level& L = problem.levels[i];
    const int m = static_cast<int>(L.A.rows());
    char buf[200];
    if (L.A.cols() != n && !(m == 0 && L.A.cols() == 0)) {
      std::snprintf(buf, sizeof buf, "level %d: A has %d columns, expected num_variables = %d", i,
                    static_cast<int>(L.A.cols()), n);
      return buf;
    }
    if (L.lb.size() != m) {
      std::snprintf(buf, sizeof buf, "level %d: lb has %d entries, expected %d (the rows of A)", i,
                    static_cast<int>(L.lb.size()), m);
      return buf;
    }
    if (L.ub.size() != m) {
      std::snprintf(buf, sizeof buf, "level %d: ub has %d entries, expected %d (the rows of A)", i,
                    static_cast<int>(L.ub.size()), m);
      return buf;
    }
    const bool no_bounds = L.x_lb.size() == 0 && L.x_ub.size() == 0;
    if (!no_bounds && (L.x_lb.size() != n || L.x_ub.size() != n)) {
      std::snprintf(buf, sizeof buf,
                    "level %d: x_lb has %d entries and x_ub %d, expected both 0 or both num_variables = %d", i,
                    static_cast<int>(L.x_lb.size()), static_cast<int>(L.x_ub.size()), n);
      return buf;
    }
    // Fast paths (vectorized, every solve): only a level that fails them is
    // scanned element by element for the message.
    if (!all_finite(L.A))
    for (int c = 0; c < L.A.cols(); ++c)
      for (int r = 0; r < m; ++r)
        if (!std::isfinite(L.A(r, c))) {
          std::snprintf(buf, sizeof buf, "level %d row %d column %d: A is %s", i, r, c,
                        std::isnan(L.A(r, c)) ? "NaN" : "inf");
          return buf;
        }
    // lb <= ub (false for NaN), lb < +inf, ub > -inf: what check_bounds accepts.
    const bool rows_ok = m == 0 || ((L.lb.array() <= L.ub.array()).all() &&
                                    (L.lb.array() < std::numeric_limits<double>::infinity()).all() &&
                                    (L.ub.array() > -std::numeric_limits<double>::infinity()).all());
    if (!rows_ok)
    for (int r = 0; r < m; ++r) {
      std::string e = check_bounds(L.lb[r], L.ub[r], "lb", "ub");
      if (!e.empty()) return where(i, "row", r) + e;
    }
    if (!no_bounds)
      for (int j = 0; j < n; ++j) {
        std::string e = check_bounds(L.x_lb[j], L.x_ub[j], "x_lb", "x_ub");
        if (!e.empty()) return where(i, "bound", j) + e;
      }
  }
  return {};
}

namespace {
inline double violation_of(double ax, double lb, double ub) {
  if (ax > ub) return ax - ub;
  if (ax < lb) return ax - lb;
  return 0.0;
}
}  // namespace

void evaluate(const Problem& problem, const Eigen::VectorXd& x, Result& result) {
  const int P = static_cast<int>(problem.levels.size());
  result.violation.resize(P);
  result.bound_violation.resize(P);
  result.squared_norm.resize(P);
  for (int i = 0; i < P; ++i) {
    const Level& L = problem.levels[i];
    const int m = static_cast<int>(L.A.rows());
    Eigen::VectorXd& v = result.violation[i];
    v.resize(m);
    if (m > 0) {
      if (L.A.cols() == x.size() && x.size() > 0)
        v.noalias() = L.A * x;
      else
        v.setZero();
    }
    for (int r = 0; r < m; ++r) v[r] = violation_of(v[r], L.lb[r], L.ub[r]);
    Eigen::VectorXd& bv = result.bound_violation[i];
    const int nb = static_cast<int>(std::min(L.x_lb.size(), x.size()));
    bv.resize(L.x_lb.size() == 0 ? 0 : nb);
    for (int j = 0; j < bv.size(); ++j) bv[j] = violation_of(x[j], L.x_lb[j], L.x_ub[j]);
    result.squared_norm[i] = v.squaredNorm() + bv.squaredNorm();
  }
}

}  // namespace safewalk::solver
