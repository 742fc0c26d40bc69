// CascadeSolver: the straightforward reference of Algorithm 1 (5.15-5.16).
// One QP per level in the variables (x, v):
//     minimize 1/2 ||v||^2   s.t.  lb_k <= A_k x - v <= ub_k,
//                                  lb_j + v_j* <= A_j x <= ub_j + v_j*   (j < k),
// solved by a textbook primal active-set method whose equality-constrained
// subproblems are solved through the full KKT system with a complete
// orthogonal decomposition (minimum-norm step). Rows of earlier levels with a
// nonzero v_j* are equalities (their minimizers, 5.16); the others keep their
// bounds. Slow, simple, allocates freely: it is
// the tests' oracle, not the production solver.
#include "safewalk/solver/lexls.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace safewalk::solver {

namespace {

using Clock = std::chrono::steady_clock;

// The reference's own numerical thresholds (it shares none with LexLsSolver).
constexpr double kKktRankThreshold = 1e-11;   // relative threshold of the KKT system's decomposition
constexpr double kNegligibleStep = 1e-9;      // |dz| below this x (1 + |z|) is round-off, no step
constexpr double kParallelToStep = 1e-13;     // c.dz below this x |c| |dz|: the row does not block
constexpr double kOnItsBound = 1e-12;         // a violated row this close to its bound starts in W
constexpr int kIterationsPerUnknown = 50;     // iteration cap of one level's QP: 50 (N + nc) + 100
constexpr int kMinIterations = 100;
constexpr double kTinyNorm = 1e-300;          // floor of a constraint's norm (a zero row)

struct DenseLevel {
  Eigen::MatrixXd A;  // rows of A and the simple-bound rows
  Eigen::VectorXd lb, ub;
};

// Hard constraints of the earlier levels: lo <= H x <= hi.
struct HardRows {
  Eigen::MatrixXd H;
  Eigen::VectorXd lo, hi;
};

// One constraint c z <= d (or = d when eq) of a level's QP in z = (x, v).
struct Constraint {
  Eigen::VectorXd c;
  double d;
  bool eq;
  int level_row;  // index into the level's non-free rows, or -1 for hard rows
};

double row_tolerance(const Settings& s, const Eigen::VectorXd& a, double lb, double ub) {
  double b = 0.0;
  if (std::isfinite(lb)) b = std::abs(lb);
  if (std::isfinite(ub)) b = std::max(b, std::abs(ub));
  return s.feasibility_tolerance * std::max(1.0, a.norm() + b);
}

double violation_of(double ax, double lb, double ub) {
  if (ax > ub) return ax - ub;
  if (ax < lb) return ax - lb;
  return 0.0;
}

// The problem's levels with their simple bounds as rows, and the damping
// level (5.17) last when the settings ask for it.
std::vector<DenseLevel> dense_levels(const Problem& problem, const Settings& settings) {
  const int n = problem.num_variables;
  std::vector<DenseLevel> levels;
  for (const Level& L : problem.levels) {
    const int m = static_cast<int>(L.A.rows()), nb = static_cast<int>(L.x_lb.size());
    DenseLevel D;
    D.A = Eigen::MatrixXd::Zero(m + nb, n);
    D.lb.resize(m + nb);
    D.ub.resize(m + nb);
    if (m > 0 && n > 0) D.A.topRows(m) = L.A;
    D.lb.head(m) = L.lb;
    D.ub.head(m) = L.ub;
    for (int j = 0; j < nb; ++j) {
      D.A(m + j, j) = 1.0;
      D.lb[m + j] = L.x_lb[j];
      D.ub[m + j] = L.x_ub[j];
    }
    levels.push_back(std::move(D));
  }
  if (settings.regularization > 0.0) {
    DenseLevel D;
    D.A = settings.regularization * Eigen::MatrixXd::Identity(n, n);
    D.lb = Eigen::VectorXd::Zero(n);
    D.ub = Eigen::VectorXd::Zero(n);
    levels.push_back(std::move(D));
  }
  return levels;
}

// The constraints of level D's QP in z = (x, v): its non-free rows `rows`
// with their slacks, then the hard rows of the earlier levels.
std::vector<Constraint> level_constraints(const DenseLevel& D, const std::vector<int>& rows,
                                          const HardRows& hard, int n) {
  const int q = static_cast<int>(rows.size());
  const int N = n + q;
  std::vector<Constraint> cons;
  for (int i = 0; i < q; ++i) {
    const int r = rows[i];
    Eigen::VectorXd c = Eigen::VectorXd::Zero(N);
    c.head(n) = D.A.row(r).transpose();
    c[n + i] = -1.0;
    if (D.lb[r] == D.ub[r]) {
      cons.push_back({c, D.lb[r], true, i});
    } else {
      if (std::isfinite(D.ub[r])) cons.push_back({c, D.ub[r], false, i});
      if (std::isfinite(D.lb[r])) cons.push_back({-c, -D.lb[r], false, i});
    }
  }
  for (int h = 0; h < hard.H.rows(); ++h) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(N);
    c.head(n) = hard.H.row(h).transpose();
    if (hard.lo[h] == hard.hi[h]) {
      cons.push_back({c, hard.hi[h], true, -1});
      continue;
    }
    if (std::isfinite(hard.hi[h])) cons.push_back({c, hard.hi[h], false, -1});
    if (std::isfinite(hard.lo[h])) cons.push_back({-c, -hard.lo[h], false, -1});
  }
  return cons;
}

// Level k's QP, minimize 1/2 ||v||^2 over the constraints, from z by the
// primal active-set method; counts into info. True when optimal.
bool solve_level_qp(const std::vector<Constraint>& cons, int n, int q, const Settings& settings,
                    Eigen::VectorXd& z, Info& info) {
  const int N = n + q;
  const int nc = static_cast<int>(cons.size());
  std::vector<double> cnorm(nc);
  for (int j = 0; j < nc; ++j) cnorm[j] = std::max(cons[j].c.norm(), kTinyNorm);

  std::vector<char> in_w(nc, 0);
  for (int j = 0; j < nc; ++j) {
    if (cons[j].eq) in_w[j] = 1;
    else if (cons[j].level_row >= 0 && z[n + cons[j].level_row] != 0.0 &&
             std::abs(cons[j].c.dot(z) - cons[j].d) <= kOnItsBound * (1.0 + std::abs(cons[j].d)))
      in_w[j] = 1;
  }

  const int max_iter = kIterationsPerUnknown * (N + nc) + kMinIterations;
  for (int iter = 0; iter < max_iter; ++iter) {
    if (info.iterations >= settings.max_iterations) return false;
    ++info.iterations;
    std::vector<int> W;
    for (int j = 0; j < nc; ++j)
      if (in_w[j]) W.push_back(j);
    const int w = static_cast<int>(W.size());
    if (N == 0) return true;
    // KKT: [Hs C^T; C 0] [dz; lambda] = [-g; d - C z], Hs = diag(0_n, I_q), g = (0, v).
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N + w, N + w);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(N + w);
    for (int i = 0; i < q; ++i) {
      K(n + i, n + i) = 1.0;
      rhs[n + i] = -z[n + i];
    }
    for (int a = 0; a < w; ++a) {
      const Constraint& c = cons[W[a]];
      K.block(N + a, 0, 1, N) = c.c.transpose();
      K.block(0, N + a, N, 1) = c.c;
      rhs[N + a] = c.d - c.c.dot(z);
    }
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
    cod.setThreshold(kKktRankThreshold);
    cod.compute(K);
    const Eigen::VectorXd sol = cod.solve(rhs);
    Eigen::VectorXd dz = sol.head(N);
    // A step at round-off level is no step (else a dependent constraint
    // could block it and the method would cycle on numerical noise).
    if (dz.norm() <= kNegligibleStep * (1.0 + z.norm())) dz.setZero();
    if (!sol.allFinite()) {
      info.status = Status::NumericalError;
      return false;
    }
    // Ratio test over the constraints not in W.
    const double dznorm = dz.norm();
    double alpha = 1.0;
    int block = -1;
    if (dznorm > 0.0)
      for (int j = 0; j < nc; ++j) {
        if (in_w[j]) continue;
        const double cd = cons[j].c.dot(dz);
        if (cd <= kParallelToStep * cnorm[j] * dznorm) continue;
        const double step = std::max(0.0, cons[j].d - cons[j].c.dot(z)) / cd;
        if (step < alpha) {
          alpha = step;
          block = j;
        }
      }
    z += alpha * dz;
    if (block >= 0) {
      in_w[block] = 1;
      ++info.activations;
      continue;
    }
    // Multipliers of the inequalities in W must be >= 0.
    const double scale = 1.0 + z.tail(q).lpNorm<Eigen::Infinity>();
    int worst = -1;
    double worst_val = -settings.dual_tolerance;
    for (int a = 0; a < w; ++a) {
      if (cons[W[a]].eq) continue;
      const double lam = sol[N + a] * cnorm[W[a]] / scale;
      if (lam < worst_val) {
        worst_val = lam;
        worst = W[a];
      }
    }
    if (worst < 0) return true;
    in_w[worst] = 0;
    ++info.deactivations;
  }
  return false;
}

// Fixes level D's optimal violations (5.16) for the next levels: a row with
// a nonzero violation (or an equality) becomes the equality a x = bound + v*;
// a satisfied row stays the inequality lb <= a x <= ub.
void fix_level(const DenseLevel& D, const std::vector<int>& rows, const Eigen::VectorXd& x,
               const Settings& settings, HardRows& hard) {
  const int q = static_cast<int>(rows.size());
  const int h0 = static_cast<int>(hard.H.rows());
  hard.H.conservativeResize(h0 + q, x.size());
  hard.lo.conservativeResize(h0 + q);
  hard.hi.conservativeResize(h0 + q);
  for (int i = 0; i < q; ++i) {
    const int r = rows[i];
    const Eigen::VectorXd a = D.A.row(r).transpose();
    const double ax = a.dot(x);
    const double v = violation_of(ax, D.lb[r], D.ub[r]);
    const double t = row_tolerance(settings, a, D.lb[r], D.ub[r]);
    hard.H.row(h0 + i) = a.transpose();
    if (D.lb[r] == D.ub[r] || std::abs(v) > t) {
      hard.lo[h0 + i] = hard.hi[h0 + i] = (v > 0.0 ? D.ub[r] : D.lb[r]) + v;
    } else {
      hard.lo[h0 + i] = D.lb[r];
      hard.hi[h0 + i] = D.ub[r];
    }
  }
}

// The active set read off the final point (within each row's tolerance).
void read_active_set(const Problem& problem, const std::vector<DenseLevel>& levels, const Eigen::VectorXd& x,
                     const Settings& settings, ActiveSet& out) {
  const int P = static_cast<int>(problem.levels.size());
  out.rows.resize(P);
  out.bounds.resize(P);
  for (int k = 0; k < P; ++k) {
    const DenseLevel& D = levels[k];
    const int m = static_cast<int>(problem.levels[k].A.rows());
    out.rows[k].assign(m, Bound::Inactive);
    out.bounds[k].assign(D.A.rows() - m, Bound::Inactive);
    for (int r = 0; r < D.A.rows(); ++r) {
      const Eigen::VectorXd a = D.A.row(r).transpose();
      const double ax = a.dot(x);
      const double t = row_tolerance(settings, a, D.lb[r], D.ub[r]);
      Bound b = Bound::Inactive;
      if (D.lb[r] == D.ub[r]) b = Bound::Equality;
      else if (ax >= D.ub[r] - t) b = Bound::Upper;
      else if (ax <= D.lb[r] + t) b = Bound::Lower;
      if (r < m) out.rows[k][r] = b;
      else out.bounds[k][r - m] = b;
    }
  }
}

}  // namespace

CascadeSolver::CascadeSolver(const Settings& settings) : settings_(settings) {
  const std::string e = settings.validate();
  if (!e.empty()) throw std::invalid_argument("safewalk::solver::Settings: " + e);
}

const Result& CascadeSolver::solve(const Problem& problem, const WarmStart& warm_start) {
  const auto t0 = Clock::now();
  Result& res = result_;
  res = Result{};
  Info& info = res.info;
  const std::string msg = check_problem(problem);
  if (!msg.empty()) {
    info.status = Status::InvalidInput;
    info.message = msg;
    res.x = Eigen::VectorXd::Zero(std::max(problem.num_variables, 0));
    return res;
  }
  const int n = problem.num_variables;
  const std::vector<DenseLevel> levels = dense_levels(problem, settings_);

  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  if (warm_start.x != nullptr && warm_start.x->size() == n && warm_start.x->allFinite()) x = *warm_start.x;
  const auto t_setup = Clock::now();
  info.setup_time_s = std::chrono::duration<double>(t_setup - t0).count();
  info.status = Status::Solved;

  HardRows hard{Eigen::MatrixXd(0, n), Eigen::VectorXd(0), Eigen::VectorXd(0)};
  for (std::size_t k = 0; k < levels.size() && info.status == Status::Solved; ++k) {
    const DenseLevel& D = levels[k];
    std::vector<int> rows;  // the level's non-free rows
    for (int r = 0; r < D.A.rows(); ++r)
      if (!(D.lb[r] == -kInfinity && D.ub[r] == kInfinity)) rows.push_back(r);
    const int q = static_cast<int>(rows.size());
    const std::vector<Constraint> cons = level_constraints(D, rows, hard, n);
    Eigen::VectorXd z(n + q);
    z.head(n) = x;
    for (int i = 0; i < q; ++i) z[n + i] = violation_of(D.A.row(rows[i]).dot(x), D.lb[rows[i]], D.ub[rows[i]]);
    const bool done = solve_level_qp(cons, n, q, settings_, z, info);
    x = z.head(n);
    if (!done && info.status == Status::Solved) info.status = Status::MaxIterations;
    fix_level(D, rows, x, settings_, hard);
  }

  res.x = x;
  evaluate(problem, x, res);
  read_active_set(problem, levels, x, settings_, res.active_set);
  info.active_set_changes = info.activations + info.deactivations;
  info.solve_time_s = std::chrono::duration<double>(Clock::now() - t_setup).count();
  return res;
}

}  // namespace safewalk::solver
