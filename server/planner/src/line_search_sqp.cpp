#include "line_search_sqp.hpp"

#include "sqp.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::planner {
namespace {

constexpr double kInf = solver::kInfinity;
// The central differences of the rows in tau (s) and in a yaw (rad): the
// rows are quadratic in tau (exact then) and smooth in the yaws; at these
// steps the error is round-off, about 1e-10 of the rows' values.
constexpr double kTauStep = 1e-6;
constexpr double kThetaStep = 1e-6;
// Algorithm 2: eta of the sufficient decrease (6.18), in (0, 0.5).
constexpr double kArmijo = 1e-4;
// (6.20)-(6.21): rho of the penalty's choice, in (0, 1).
constexpr double kPenaltyRho = 0.5;
// mu above the bound (6.21), and its value at the start of each problem (it
// never decreases within a problem; decisions.md: a start at 1000 gained no
// feasibility).
constexpr double kPenaltyMargin = 1e-3;
constexpr double kInitialPenalty = 1.0;
// alpha halves at most this many times (alpha >= 2^-30); no sufficient
// decrease then: x_k kept, termination "line_search".
constexpr int kMaxHalvings = 30;
// m: a hard row violated by more than this in the QP's answer made the QP
// use level 1's least-squares relaxation (SqpStats::relaxed).
constexpr double kExactlyHeld = 1e-10;

bool finite(double v) { return v > -kInf && v < kInf; }
bool held(solver::Bound b) { return b != solver::Bound::Inactive; }

// The distance of v to [lb, ub], signed (negative below lb).
double outside(double v, double lb, double ub) { return v < lb ? v - lb : (v > ub ? v - ub : 0.0); }

// The largest violation of the rows and simple bounds of L at z.
double linear_violation(const solver::Level& L, const Eigen::VectorXd& z) {
  double worst = 0.0;
  for (int r = 0; r < L.A.rows(); ++r) worst = std::max(worst, std::abs(outside(L.A.row(r).dot(z), L.lb(r), L.ub(r))));
  for (int k = 0; k < L.x_lb.size(); ++k) worst = std::max(worst, std::abs(outside(z(k), L.x_lb(k), L.x_ub(k))));
  return worst;
}

// rad, m: the central differences of a corner row in a yaw and in the
// other variables.
constexpr double kCornerStep = 1e-6;

}  // namespace

double objective_value(const solver::Level& objective, const Eigen::VectorXd& z) {
  double f = 0.0;
  for (int r = 0; r < objective.A.rows(); ++r) {
    const double e = outside(objective.A.row(r).dot(z), objective.lb(r), objective.ub(r));
    f += 0.5 * e * e;
  }
  return f;
}

double objective_at(SqpProblem& p, const PeriodData& d, double phase_tau, const SqpBox& box, const Eigen::VectorXd& z) {
  p.build(d, phase_tau, box, z);
  return objective_value(p.problem().levels.back(), z);
}

SqpBox point_box(const SqpProblem& p, const Eigen::VectorXd& z) {
  SqpBox b;
  const double tau = z(p.tau_var());
  b.tau = {tau, tau};
  for (int j = 1; j <= p.footstep_variables(); ++j) b.theta.push_back({z(p.theta_var(j)), z(p.theta_var(j))});
  return b;
}

void LineSearchModel::add_derivative(SqpProblem& p, const PeriodData& d, double phase_tau, const Eigen::VectorXd& z,
                                     int var, double h) {
  const std::size_t constraint_levels = qp_.levels.size() - 1;
  std::vector<solver::Level> minus(constraint_levels), plus(constraint_levels);
  for (const double sign : {-1.0, 1.0}) {
    Eigen::VectorXd zp = z;
    zp(var) += sign * h;
    p.build(d, phase_tau, point_box(p, zp), zp);
    for (std::size_t l = 0; l < constraint_levels; ++l) (sign < 0 ? minus : plus)[l] = p.problem().levels[l];
  }
  for (std::size_t l = 0; l < constraint_levels; ++l) {
    const solver::Level& B = base_.levels[l];
    solver::Level& Q = qp_.levels[l];
    for (int r = 0; r < B.A.rows(); ++r) {
      const double v = B.A.row(r).dot(z);
      // The side the row is nearer at z (its derivative is the row's).
      const bool lower = finite(B.lb(r)) && (!finite(B.ub(r)) || v - B.lb(r) <= B.ub(r) - v);
      if (!lower && !finite(B.ub(r))) continue;  // a free row
      const auto bound = [&](const solver::Level& L) { return lower ? L.lb(r) : L.ub(r); };
      const double bm = bound(minus[l]), bp = bound(plus[l]);
      if (!finite(bm) || !finite(bp)) continue;  // a row that is free on one side (a person out of reach)
      const double g = ((plus[l].A.row(r).dot(z) - bp) - (minus[l].A.row(r).dot(z) - bm)) / (2.0 * h);
      // A0 z + g (z_var - z_k,var) within the bounds of z_k.
      Q.A(r, var) += g;
      if (finite(Q.lb(r))) Q.lb(r) += g * z(var);
      if (finite(Q.ub(r))) Q.ub(r) += g * z(var);
    }
  }
}

void LineSearchModel::linearize(SqpProblem& p, const RobotParams& robot, const PeriodData& d, double phase_tau,
                                const SqpBox& box, const Eigen::VectorXd& z) {
  z_k_ = z;
  // The objective (and the bounds of the box) at z.
  p.build(d, phase_tau, box, z);
  qp_ = p.problem();
  const solver::Level& objective = qp_.levels.back();
  residual_.resize(objective.A.rows());
  for (int r = 0; r < objective.A.rows(); ++r)
    residual_(r) = outside(objective.A.row(r).dot(z), objective.lb(r), objective.ub(r));
  // The exact constraints at z's tau and yaws.
  p.build(d, phase_tau, point_box(p, z), z);
  base_ = p.problem();
  for (std::size_t l = 0; l + 1 < qp_.levels.size(); ++l) {
    qp_.levels[l].A = base_.levels[l].A;
    qp_.levels[l].lb = base_.levels[l].lb;
    qp_.levels[l].ub = base_.levels[l].ub;
  }
  at_z_.f = objective_value(objective, z);
  at_z_.l1 = at_z_.worst = 0.0;
  const solver::Level& H = base_.levels[0];
  for (int r = 0; r < H.A.rows(); ++r) {
    const double v = std::abs(outside(H.A.row(r).dot(z), H.lb(r), H.ub(r)));
    at_z_.l1 += v;
    at_z_.worst = std::max(at_z_.worst, v);
  }
  // Their first-order terms in tau and in the yaws the box leaves free.
  if (!box.tau.collapsed()) add_derivative(p, d, phase_tau, z, p.tau_var(), kTauStep);
  for (int j = 1; j <= p.footstep_variables(); ++j)
    if (!box.theta[static_cast<std::size_t>(j - 1)].collapsed())
      add_derivative(p, d, phase_tau, z, p.theta_var(j), kThetaStep);
  // The tags and the feet (SqpProblem::foot at a point's own tau) do not
  // depend on the box of the last build.
  split_steps(p, robot, z);
}

// Foot j's inner corner (cx forward, on the side of foot j-1) past foot
// j-1's inner edge plus the gap: >= 0 when met (7.11c, the feet apart).
double corner_row(const SqpProblem& p, const RobotParams& robot, const Eigen::VectorXd& v, int j, double cx) {
  const SafeRowsInput& in = p.safe_input();
  const auto yaw = [&](int f) { return f == 0 ? in.support.theta : v(p.theta_var(f)); };
  const bool left = ((j - 1) % 2 == 0) == (in.support.side == Side::Left);  // foot j-1 a left foot
  const double sign = left ? -1.0 : 1.0;
  const double tp = yaw(j - 1), tj = yaw(j);
  const Vec2 ey_prev(-std::sin(tp), std::cos(tp));
  const Vec2 ex(std::cos(tj), std::sin(tj)), ey(-std::sin(tj), std::cos(tj));
  const Vec2 corner = p.foot(v, j) + cx * ex - sign * (robot.foot_width / 2) * ey;
  return sign * ey_prev.dot(corner - p.foot(v, j - 1)) - (robot.foot_width / 2 + robot.d0);
}

void LineSearchModel::split_steps(const SqpProblem& p, const RobotParams& robot, const Eigen::VectorXd& z) {
  const std::vector<RowTag>& tags = p.tags(0);
  solver::Level& Q = qp_.levels[0];
  std::vector<std::pair<int, int>> steps;  // (row, foot)
  for (int r = 0; r < Q.A.rows() && r < static_cast<int>(tags.size()); ++r) {
    const RowTag& t = tags[static_cast<std::size_t>(r)];
    if (t.kind != RowKind::Step || t.sample < 1 || (!finite(Q.lb(r)) && !finite(Q.ub(r)))) continue;
    steps.emplace_back(r, p.layout().foot_at(t.sample));
  }
  corners_.clear();
  const int n = static_cast<int>(z.size()), first_new = static_cast<int>(Q.A.rows());
  Q.A.conservativeResize(first_new + static_cast<int>(steps.size()), Eigen::NoChange);
  Q.lb.conservativeResize(Q.A.rows());
  Q.ub.conservativeResize(Q.A.rows());
  Eigen::VectorXd v = z;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const int j = steps[k].second;
    for (const int side : {0, 1}) {
      const double cx = (side == 0 ? 0.5 : -0.5) * robot.foot_length;
      const int r = side == 0 ? steps[k].first : first_new + static_cast<int>(k);
      corners_.push_back({r, j, cx});
      const double g = corner_row(p, robot, z, j, cx);
      Eigen::RowVectorXd grad(n);
      for (int c = 0; c < n; ++c) {
        v(c) = z(c) + kCornerStep;
        const double up = corner_row(p, robot, v, j, cx);
        v(c) = z(c) - kCornerStep;
        grad(c) = (up - corner_row(p, robot, v, j, cx)) / (2.0 * kCornerStep);
        v(c) = z(c);
      }
      // g(z_k) + grad (z - z_k) >= 0
      Q.A.row(r) = grad;
      Q.lb(r) = grad.dot(z) - g;
      Q.ub(r) = kInf;
    }
  }
}

double LineSearchModel::objective_slope(const Eigen::VectorXd& step) const {
  return residual_.dot(qp_.levels.back().A * step);
}


LineSearchModel::Values LineSearchModel::evaluate(SqpProblem& p, const PeriodData& d, double phase_tau,
                                                  const SqpBox& box, const Eigen::VectorXd& z) {
  Values out;
  if (!z.allFinite()) return {kInf, kInf, kInf};  // never accepted
  out.f = objective_at(p, d, phase_tau, box, z);
  p.build(d, phase_tau, point_box(p, z), z);
  trial_hard_ = p.problem().levels[0];
  for (int r = 0; r < trial_hard_.A.rows(); ++r) {
    const double v = std::abs(outside(trial_hard_.A.row(r).dot(z), trial_hard_.lb(r), trial_hard_.ub(r)));
    out.l1 += v;
    out.worst = std::max(out.worst, v);
  }
  return out;
}

bool LineSearchModel::correction(const SqpProblem& p, const RobotParams& robot, const solver::ActiveSet& active,
                                 const Eigen::VectorXd& trial, Eigen::VectorXd& p_hat) const {
  const solver::Level& Q = qp_.levels[0];
  const std::vector<solver::Bound> none;
  const auto& rows = active.rows.empty() ? none : active.rows[0];
  const auto& bounds = active.bounds.empty() ? none : active.bounds[0];
  std::vector<int> W;
  for (int r = 0; r < static_cast<int>(rows.size()) && r < Q.A.rows(); ++r)
    if (held(rows[static_cast<std::size_t>(r)])) W.push_back(r);
  std::vector<int> B;
  for (int k = 0; k < static_cast<int>(bounds.size()) && k < Q.x_lb.size(); ++k)
    if (held(bounds[static_cast<std::size_t>(k)])) B.push_back(k);
  const int m = static_cast<int>(W.size() + B.size()), n = static_cast<int>(trial.size());
  if (m == 0) return false;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, n);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(m);  // c_W(trial): the held rows' values past their bound
  for (std::size_t k = 0; k < W.size(); ++k) {
    const int r = W[k];
    A.row(static_cast<Eigen::Index>(k)) = Q.A.row(r);
    const auto corner = std::find_if(corners_.begin(), corners_.end(), [&](const Corner& e) { return e.row == r; });
    if (corner != corners_.end()) {  // held at its lower bound, 0
      c(static_cast<Eigen::Index>(k)) = corner_row(p, robot, trial, corner->foot, corner->cx);
      continue;
    }
    const double v = trial_hard_.A.row(r).dot(trial);
    const solver::Bound b = rows[static_cast<std::size_t>(r)];
    c(static_cast<Eigen::Index>(k)) = v - (b == solver::Bound::Upper ? trial_hard_.ub(r) : trial_hard_.lb(r));
  }
  if (!c.allFinite()) return false;
  for (std::size_t k = 0; k < B.size(); ++k) A(static_cast<Eigen::Index>(W.size() + k), B[k]) = 1.0;  // c = 0: kept
  p_hat = A.completeOrthogonalDecomposition().solve(-c);  // the least-norm solution of A p_hat = -c (6.22)-(6.23)
  return p_hat.allFinite();
}

// Algorithm 2: from the first iterate of solve() (z_k_), Newton iterations
// on the QP of LineSearchModel, phi_1 (6.17) with mu (6.21), the full step,
// then the second-order correction (6.22), then alpha halved until (6.18).
void SqpSolver::solve_line_search(PeriodData& data) {
  const auto& m = config_.mpc;
  const double eps = config_.sqp.tolerance;
  // The period's box: the configured widths around the first iterate (the
  // same search set as Safe SQP's first box; not a trust region).
  SqpBox box;
  box.theta.resize(box_.theta.size());
  box_at(data, 1.0, box);
  LineSearchModel::Values now = line_search_.evaluate(problem_, data, m.tau, box, z_k_);
  double mu = kInitialPenalty;
  const auto clamp_to_box = [&](Eigen::VectorXd& z) {
    z(problem_.tau_var()) = std::clamp(z(problem_.tau_var()), box.tau.lo, box.tau.hi);
    for (int j = 1; j <= problem_.footstep_variables(); ++j) {
      const Interval& t = box.theta[static_cast<std::size_t>(j - 1)];
      z(problem_.theta_var(j)) = std::clamp(z(problem_.theta_var(j)), t.lo, t.hi);
    }
  };
  stats_.termination = "max_iterations";
  for (int k = 1; k <= config_.sqp.max_iterations; ++k) {
    line_search_.linearize(problem_, config_.robot, data, m.tau, box, z_k_);
    const solver::Result& r = solve_qp(line_search_.qp(), k, data);
    if (r.info.status != solver::Status::Solved) {
      stats_.termination = "solver";
      break;
    }
    stats_.relaxed = stats_.relaxed || linear_violation(line_search_.qp().levels[0], r.x) > kExactlyHeld;
    const Eigen::VectorXd p = r.x - z_k_;
    SqpIterate it;
    it.method = SqpMethod::LineSearch;
    it.iteration = k;
    const double slope = line_search_.objective_slope(p);
    if (now.l1 > 0.0) mu = std::max(mu, slope / ((1.0 - kPenaltyRho) * now.l1) + kPenaltyMargin);  // (6.21)
    const double D = slope - mu * now.l1;  // (6.19)
    const double phi = now.f + mu * now.l1;
    const auto merit = [&](const LineSearchModel::Values& v) { return v.f + mu * v.l1; };
    it.mu = mu;
    it.merit = phi;
    it.directional_derivative = D;
    Eigen::VectorXd trial = z_k_ + p;
    LineSearchModel::Values v = line_search_.evaluate(problem_, data, m.tau, box, trial);
    double alpha = 1.0;
    bool accepted = merit(v) <= phi + kArmijo * D;
    if (!accepted) {
      Eigen::VectorXd p_hat;
      if (line_search_.correction(problem_, config_.robot, r.active_set, trial, p_hat)) {
        Eigen::VectorXd corrected = trial + p_hat;
        clamp_to_box(corrected);
        const LineSearchModel::Values vc = line_search_.evaluate(problem_, data, m.tau, box, corrected);
        if (merit(vc) <= phi + kArmijo * D) {
          accepted = it.correction = true;
          trial = corrected;
          v = vc;
        }
      }
    }
    for (int h = 0; !accepted && h < kMaxHalvings; ++h) {
      alpha *= 0.5;
      trial = z_k_ + alpha * p;
      v = line_search_.evaluate(problem_, data, m.tau, box, trial);
      accepted = merit(v) <= phi + kArmijo * alpha * D;
    }
    it.accepted = accepted;
    if (!accepted) {
      it.merit_next = phi;
      it.violation = now.worst;
      record(it);
      stats_.termination = "line_search";
      break;
    }
    it.alpha = alpha;
    it.merit_next = merit(v);
    it.violation = v.worst;
    record(it);
    const double step = (trial - z_k_).norm();
    z_k_ = trial;
    now = v;
    if (now.worst <= eps) {  // ||c^-|| <= eps: the first feasible iterate (section 8.3)
      stats_.first_feasible_iteration = k;
      stats_.termination = "feasible";
      break;
    }
    if (step <= eps) {
      stats_.termination = "step";
      break;
    }
  }
  z_ = z_k_;
  feasible_ = now.worst <= eps;
  // Leave problem_ built at the answer (its reports read the last build).
  problem_.build(data, m.tau, point_box(problem_, z_), z_);
}

}  // namespace safewalk::planner
