// The fixed-timing problem (ProblemBuilder) and the nonlinear MPC's QP on a
// point box (SqpProblem) compared as lexicographic problems; a planner's
// periods rebuilt outside it (PeriodReplica); and a referee of its plans
// (Referee): the period's two problems compared, the fixed-timing one and
// the QP solved cold, the plan's lexicographic objective against the cold
// optimum's, and how well that optimum is determined (Conditioning,
// edge_level).
//
// Comparison: every row of both is written in the free variables of the QP
// (the accelerations and the constant parts of the feet; tau and the yaws
// are pinned by the box), the fixed-timing jerks and feet being an affine
// map of them (SqpProblem::fixed_timing). A level is then a sum of penalty
// terms w^2 dist(a^T z, bound)^2, one per finite bound of a row (or of a
// simple bound, a row of one variable) with a
// unit direction a: two levels are the same lexicographic level when their
// terms (direction, side, bound, weight) agree, up to one common factor of
// the weights (a level scaled as a whole has the same minimizers). Terms of
// one direction, side and bound are summed (duplicated rows weigh more).
#pragma once

#include "closed_loop.hpp"
#include "crowd_prediction.hpp"
#include "previous_plan.hpp"
#include "problem.hpp"
#include "sqp_problem.hpp"
#include "static_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace safewalk::planner::test {

/// A wall of people walking at the robot (9 abreast, 1 m apart, at x):
/// nowhere to go (alarms, emergency stops, the deferrable stop's shorter
/// horizons, Hierarchies 4 and 5 relaxing the robot's rows).
inline std::vector<Person> wall_of_people(double x, double speed) {
  constexpr int kPeople = 9;
  constexpr double kFirstY = -4.0, kSpacing = 1.0, kRadius = 0.5;  // m
  std::vector<Person> out;
  for (int k = 0; k < kPeople; ++k) {
    Person p;
    p.id = static_cast<std::uint32_t>(k);
    p.position = Vec2(x, kFirstY + k * kSpacing);
    p.velocity = Vec2(-speed, 0.0);
    p.radius = kRadius;
    out.push_back(p);
  }
  return out;
}

constexpr double kSameDirection = 1e-9;  // unit directions this close are the same row
constexpr double kSameBound = 1e-9;      // bounds (m, relative to 1 + |b|) this close are the same
constexpr double kSameWeight = 1e-9;     // relative: weights' ratios this close are one factor
constexpr double kZeroRow = 1e-12;       // a row with a smaller norm constrains no variable

/// One penalty term of a level: w^2 dist(a . z, [bound, inf)) (lower) or
/// (-inf, bound] (upper), a of unit norm.
struct PenaltyTerm {
  Eigen::VectorXd direction;
  bool upper = false;
  double bound = 0.0;
  double weight2 = 0.0;  // w^2, summed over the rows of the same term
  RowTag tag;            // the first row's
};

/// The same penalty: the same direction, side and bound, or the opposite
/// direction, the other side and the opposite bound (weights aside).
inline bool same_term(const PenaltyTerm& t, const PenaltyTerm& u) {
  const bool flip = t.upper != u.upper;
  const double b = flip ? -u.bound : u.bound;
  if (std::abs(t.bound - b) > kSameBound * (1 + std::abs(t.bound))) return false;
  return (flip ? (t.direction + u.direction).norm() : (t.direction - u.direction).norm()) <= kSameDirection;
}

struct LevelDifference {
  int terms_fixed = 0, terms_sqp = 0;  // after summing equal terms
  std::vector<PenaltyTerm> only_fixed, only_sqp;
  double min_ratio = 0.0, max_ratio = 0.0;  // weight2 ratios sqp / fixed of the matched terms
  PenaltyTerm min_ratio_term, max_ratio_term;
  int constant_violations = 0;  // zero rows whose bounds exclude 0 (either problem)
  bool same() const {
    return only_fixed.empty() && only_sqp.empty() && constant_violations == 0 &&
           max_ratio <= min_ratio * (1.0 + kSameWeight);
  }
};

/// The affine map from the QP's free variables to ProblemBuilder's
/// (scaled) variables at the point z of the box: x = T z_free + t.
struct FreeMap {
  Eigen::MatrixXd T;
  Eigen::VectorXd t;
  Eigen::VectorXd z0;  // z with the free variables zero (tau, yaws as given)
  int free = 0;
};

inline void to_builder_variables(const SqpProblem& sp, const PlannerConfig& cfg, const Eigen::VectorXd& z,
                                 Eigen::VectorXd& x) {
  sp.fixed_timing(z, x);
  x.head(2 * sp.horizon()) /= cfg.mpc.jerk_unit;
}

inline FreeMap free_map(const SqpProblem& sp, const PlannerConfig& cfg, const Eigen::VectorXd& z) {
  FreeMap m;
  m.free = 2 * sp.horizon() + 2 * sp.footstep_variables();
  m.z0 = z;
  m.z0.head(m.free).setZero();
  to_builder_variables(sp, cfg, m.z0, m.t);
  m.T.resize(m.t.size(), m.free);
  Eigen::VectorXd zk = m.z0, xk;
  for (int k = 0; k < m.free; ++k) {
    zk(k) = 1.0;
    to_builder_variables(sp, cfg, zk, xk);
    m.T.col(k) = xk - m.t;
    zk(k) = 0.0;
  }
  return m;
}

// Appends the terms of row (coef . z_free + offset in [lb, ub]).
inline void add_terms(const Eigen::VectorXd& coef, double offset, double lb, double ub, const RowTag& tag,
                      std::vector<PenaltyTerm>& out, int& constant_violations) {
  if (!std::isfinite(lb) && !std::isfinite(ub)) return;
  const double s = coef.norm();
  if (s < kZeroRow) {
    if (lb - offset > kSameBound || offset - ub > kSameBound) ++constant_violations;
    return;
  }
  Eigen::VectorXd d = coef / s;
  double lo = (lb - offset) / s, hi = (ub - offset) / s;
  const auto add = [&](bool upper, double b) {
    PenaltyTerm u{d, upper, b, s * s, tag};
    for (PenaltyTerm& t : out)
      if (same_term(t, u)) {
        t.weight2 += u.weight2;
        return;
      }
    out.push_back(std::move(u));
  };
  if (std::isfinite(lo)) add(false, lo);
  if (std::isfinite(hi)) add(true, hi);
}

/// The terms of level `l` of the fixed-timing problem in the QP's free variables.
inline std::vector<PenaltyTerm> fixed_terms(const ProblemBuilder& fb, const FreeMap& m, int l, int& constants) {
  std::vector<PenaltyTerm> out;
  const solver::Level& L = fb.problem().levels[static_cast<std::size_t>(l)];
  for (int r = 0; r < L.A.rows(); ++r) {
    const Eigen::VectorXd coef = (L.A.row(r) * m.T).transpose();
    add_terms(coef, L.A.row(r).dot(m.t), L.lb(r), L.ub(r), fb.tags()[static_cast<std::size_t>(l)][static_cast<std::size_t>(r)],
              out, constants);
  }
  // Simple bounds (the jerk bound): rows of one variable.
  for (int j = 0; j < L.x_lb.size(); ++j)
    add_terms(m.T.row(j).transpose(), m.t(j), L.x_lb(j), L.x_ub(j), RowTag{0, RowKind::JerkX, static_cast<std::int16_t>(j)},
              out, constants);
  return out;
}

/// The terms of level `l` of the QP, tau and the yaws at m.z0's.
inline std::vector<PenaltyTerm> sqp_terms(const SqpProblem& sp, const FreeMap& m, int l, int& constants) {
  std::vector<PenaltyTerm> out;
  const solver::Level& L = sp.problem().levels[static_cast<std::size_t>(l)];
  for (int r = 0; r < L.A.rows(); ++r) {
    const Eigen::VectorXd coef = L.A.row(r).head(m.free).transpose();
    const double offset = L.A.row(r).tail(L.A.cols() - m.free).dot(m.z0.tail(m.z0.size() - m.free));
    add_terms(coef, offset, L.lb(r), L.ub(r), sp.tags(l)[static_cast<std::size_t>(r)], out, constants);
  }
  // Simple bounds of the free variables (those of tau and the yaws pin them).
  for (int j = 0; j < std::min<int>(static_cast<int>(L.x_lb.size()), m.free); ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(m.free);
    e(j) = 1.0;
    add_terms(e, 0.0, L.x_lb(j), L.x_ub(j), RowTag{0, RowKind::JerkX, static_cast<std::int16_t>(j)}, out, constants);
  }
  return out;
}

inline LevelDifference compare_level(const ProblemBuilder& fb, const SqpProblem& sp, const FreeMap& m, int l) {
  LevelDifference d;
  const std::vector<PenaltyTerm> f = fixed_terms(fb, m, l, d.constant_violations);
  const std::vector<PenaltyTerm> q = sqp_terms(sp, m, l, d.constant_violations);
  d.terms_fixed = static_cast<int>(f.size());
  d.terms_sqp = static_cast<int>(q.size());
  std::vector<bool> used(q.size(), false);
  bool first = true;
  for (const PenaltyTerm& t : f) {
    bool found = false;
    for (std::size_t k = 0; k < q.size() && !found; ++k) {
      if (used[k] || !same_term(t, q[k])) continue;
      used[k] = found = true;
      const double ratio = q[k].weight2 / t.weight2;
      if (first || ratio < d.min_ratio) {
        d.min_ratio = ratio;
        d.min_ratio_term = t;
      }
      if (first || ratio > d.max_ratio) {
        d.max_ratio = ratio;
        d.max_ratio_term = t;
      }
      first = false;
    }
    if (!found) d.only_fixed.push_back(t);
  }
  for (std::size_t k = 0; k < q.size(); ++k)
    if (!used[k]) d.only_sqp.push_back(q[k]);
  return d;
}

inline std::string describe(const PenaltyTerm& t) {
  std::ostringstream o;
  o << to_string(t.tag.kind) << " sample " << t.tag.sample << " slot " << t.tag.slot << (t.upper ? " <= " : " >= ")
    << t.bound << " (w^2 " << t.weight2 << ")";
  return o.str();
}

/// The QP of the nonlinear formulation on the point box of `cfg` (tau,
/// every yaw at the support foot's: the box of a zero width) built for
/// `data` into sp; z is its point.
inline void build_point_qp(const PlannerConfig& cfg, const PeriodData& data, SqpProblem& sp, Eigen::VectorXd& z) {
  SqpBox box;
  box.tau = {cfg.mpc.tau, cfg.mpc.tau};
  const double yaw = data.support.theta;
  box.theta.assign(static_cast<std::size_t>(sp.footstep_variables()), Interval{yaw, yaw});
  z = Eigen::VectorXd::Zero(sp.num_variables());
  z(sp.tau_var()) = cfg.mpc.tau;
  for (int j = 1; j <= sp.footstep_variables(); ++j) z(sp.theta_var(j)) = yaw;
  sp.build(data, cfg.mpc.tau, box, z);
}

/// Both formulations' problems of one period: the fixed-timing one, the QP
/// on the point box (its point z), and the map between their variables.
struct PeriodProblems {
  ProblemBuilder fixed;
  SqpProblem qp;
  Eigen::VectorXd z;
  FreeMap map;
  PeriodProblems(const PlannerConfig& cfg, Hierarchy h, int slots, const PeriodData& data)
      : fixed(cfg, h, slots), qp(cfg, h, slots) {
    fixed.build(data);
    build_point_qp(cfg, data, qp, z);
    map = free_map(qp, cfg, z);
  }
  int levels() const { return static_cast<int>(fixed.problem().levels.size()); }
  LevelDifference level(int l) const { return compare_level(fixed, qp, map, l); }
};

/// A plan's answer in ProblemBuilder's (scaled) variables: its jerks over
/// the horizon and its footsteps 1..J (0 for the feet it has not).
inline Eigen::VectorXd builder_variables(const Plan& p, const PlannerConfig& cfg, int J) {
  const int N = cfg.mpc.horizon_samples;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * N + 2 * J);
  for (int i = 0; i < N && i < static_cast<int>(p.samples.size()); ++i)
    for (int axis = 0; axis < 2; ++axis)
      x(axis * N + i) = p.samples[static_cast<std::size_t>(i)].jerk(axis) / cfg.mpc.jerk_unit;
  for (int j = 1; j <= J && j < static_cast<int>(p.footsteps.size()); ++j)
    for (int axis = 0; axis < 2; ++axis)
      x(2 * N + axis * J + (j - 1)) = p.footsteps[static_cast<std::size_t>(j)].position(axis);
  return x;
}

/// The lexicographic objective of x: ||v_l||^2 per level of `problem`.
inline std::vector<double> level_objective(const solver::Problem& problem, const Eigen::VectorXd& x) {
  solver::Result r;
  solver::evaluate(problem, x, r);
  return r.squared_norm;
}

constexpr double kActiveTolerance = 1e-9;  // a row this close to a bound (scaled as the solver's) is held there
constexpr double kRankTolerance = 1e-10;   // singular values below this times the largest are zero

/// How well the lexicographic optimum x of `problem` is determined, level
/// by level: level l minimizes its violation in the null space Z_l of the
/// rows the earlier levels hold at x (at a bound or violated: their values
/// are fixed for the later levels). The rows level l holds at x, written in
/// Z_l, have singular values sigma; sigma_min / sigma_max (of the nonzero
/// ones) bounds how much a relative change of the level's data moves the
/// answer in that space. Z_{l+1} is what they leave of Z_l; the optimum is
/// unique when the last level leaves nothing.
struct Conditioning {
  std::vector<double> ratio;     // sigma_min / sigma_max of level l's held rows in Z_l (1 when none)
  int left = 0;                  // dim of the null space after the last level
  int worst_level = -1;          // the level of the smallest ratio
  double worst_ratio = 1.0;
};

inline Conditioning conditioning(const solver::Problem& problem, const Eigen::VectorXd& x) {
  Conditioning c;
  const int n = problem.num_variables;
  Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(n, n);
  for (std::size_t l = 0; l < problem.levels.size(); ++l) {
    const solver::Level& L = problem.levels[l];
    std::vector<Eigen::RowVectorXd> held;
    for (int r = 0; r < L.A.rows(); ++r) {
      const double v = L.A.row(r).dot(x);
      const double tol = solver::row_tolerance(kActiveTolerance, L.A.row(r).norm(), L.lb(r), L.ub(r));
      if ((std::isfinite(L.lb(r)) && v <= L.lb(r) + tol) || (std::isfinite(L.ub(r)) && v >= L.ub(r) - tol))
        held.push_back(L.A.row(r));
    }
    for (int j = 0; j < L.x_lb.size(); ++j) {
      const double tol = solver::row_tolerance(kActiveTolerance, 1.0, L.x_lb(j), L.x_ub(j));
      if ((std::isfinite(L.x_lb(j)) && x(j) <= L.x_lb(j) + tol) || (std::isfinite(L.x_ub(j)) && x(j) >= L.x_ub(j) - tol)) {
        Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(n);
        e(j) = 1.0;
        held.push_back(e);
      }
    }
    double ratio = 1.0;
    if (!held.empty() && Z.cols() > 0) {
      Eigen::MatrixXd H(static_cast<Eigen::Index>(held.size()), n);
      for (std::size_t k = 0; k < held.size(); ++k) H.row(static_cast<Eigen::Index>(k)) = held[k];
      const Eigen::MatrixXd HZ = H * Z;
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(HZ, Eigen::ComputeFullV);
      const Eigen::VectorXd& sv = svd.singularValues();
      int rank = 0;
      while (rank < sv.size() && sv(rank) > kRankTolerance * sv(0)) ++rank;
      if (rank > 0) ratio = sv(rank - 1) / sv(0);
      Z = Eigen::MatrixXd(Z * svd.matrixV().rightCols(Z.cols() - rank));
    }
    c.ratio.push_back(ratio);
    if (ratio < c.worst_ratio) {
      c.worst_ratio = ratio;
      c.worst_level = static_cast<int>(l);
    }
  }
  c.left = static_cast<int>(Z.cols());
  return c;
}

/// The period data a fixed-timing planner builds (planner.cpp,
/// prepare_period) for a velocity goal and no map, from the plans it
/// published: the tests' copy, to rebuild its problems outside it.
class PeriodReplica {
 public:
  explicit PeriodReplica(const PlannerConfig& cfg) : cfg_(cfg), crowd_(cfg), obstacles_(cfg, nullptr) {
    const int N = cfg.mpc.horizon_samples;
    data_.velocity_ref.assign(static_cast<std::size_t>(N + 1), Vec2::Zero());
    data_.obstacles.assign(static_cast<std::size_t>(N + 1), SampleHalfspace{});
    crowd_.resize(0, data_);
  }
  /// The period of state s with the observation `o` (the planner's latest)
  /// and the reference velocity v on samples 1..N.
  PeriodData& prepare(const RobotState& s, const CrowdObservation& o, const Vec2& v) {
    const auto& m = cfg_.mpc;
    const double T = m.step_duration();
    data_.x0x = AxisState(s.com.x(), s.com_velocity.x(), s.com_acceleration.x());
    data_.x0y = AxisState(s.com.y(), s.com_velocity.y(), s.com_acceleration.y());
    data_.support = s.support;
    const double left = s.support.duration - s.step_elapsed;
    data_.step_elapsed = std::clamp(T - left, T - (m.horizon_samples + 1) * m.tau, T - m.tau);
    data_.follow_tau = m.tau;
    crowd_.predict(o, s, previous_, data_);
    for (int i = 0; i <= m.horizon_samples; ++i)
      data_.velocity_ref[static_cast<std::size_t>(i)] = i == 0 ? Vec2::Zero() : v;
    data_.stopping = false;
    obstacles_.halfspaces(s, previous_, data_);
    data_.active_horizon = m.horizon_samples;
    return data_;
  }
  /// The plan the planner published for the period.
  void published(const Plan& p) { previous_.keep(p); }
  int slots() const { return crowd_.capacity(); }
  const PeriodData& data() const { return data_; }

 private:
  PlannerConfig cfg_;
  CrowdPrediction crowd_;
  StaticObstacles obstacles_;
  PreviousPlan previous_;
  PeriodData data_;
};

constexpr double kSameObjective = 1e-7;    // relative (to 1 + the value): a level's optimum reached
constexpr double kConverged = 1e-6;        // a cold solve with a larger KKT residual is no reference
constexpr double kIllConditioned = 1e-6;   // a level's sigma_min / sigma_max below this: decided by round-off
// m^2: a level's ||v||^2 in (kHeld2, kEdge2] is violated by more than the
// solver's tolerance (1e-12 m) and held at the "same plan" one (1e-7 m).
constexpr double kHeld2 = 1e-24;
constexpr double kEdge2 = 1e-14;

/// The first level but the last of `f` (||v_l||^2 per level) in (kHeld2,
/// kEdge2], -1 when none: a level at the edge of its feasibility, which
/// one solve holds and another leaves violated by round-off (5.16 then
/// fixes those violations for the later levels: another problem for them).
inline int edge_level(const std::vector<double>& f) {
  for (std::size_t l = 0; l + 1 < f.size(); ++l)
    if (f[l] > kHeld2 && f[l] <= kEdge2) return static_cast<int>(l);
  return -1;
}

/// The first level where the lexicographic objectives f and g (||v_l||^2
/// per level) differ by more than kSameObjective, -1 when none; *worse
/// whether f is the larger there.
inline int first_level_apart(const std::vector<double>& f, const std::vector<double>& g, bool* worse) {
  for (std::size_t l = 0; l < f.size(); ++l)
    if (std::abs(f[l] - g[l]) > kSameObjective * (1 + std::max(f[l], g[l]))) {
      *worse = f[l] > g[l];
      return static_cast<int>(l);
    }
  *worse = false;
  return -1;
}

/// What the referee finds of one planner's plan in its own period.
struct Judgement {
  bool same_problem = true;  // both formulations: every level the same terms
  std::string difference;    // the first level that is not, and why
  bool converged = true;     // the cold solve of the fixed-timing problem is a reference (KKT residual)
  double ratio = 1.0;        // the reference optimum's worst conditioning (Conditioning::worst_ratio)
  int ratio_level = -1;
  int left = 0;              // null space the optimum leaves (0: unique)
  int apart = -1;            // first level where the plan's objective is not the reference's
  bool worse = false;        // the plan's is the larger there
  // The QP of the nonlinear formulation solved cold, in the fixed-timing
  // variables: the first level where its objective (in the fixed-timing
  // problem) is not the reference's, and its distance to the reference.
  int qp_apart = -1;
  double qp_distance = 0.0;
  double qp_kkt = 0.0;                  // the KKT residual of its solve
  double qp_value = 0.0, value = 0.0;   // the QP's and the reference's objective at level qp_apart
  int edge = -1;  // a level at the edge of its feasibility (edge_level) in the plan, the reference or the QP's answer
  bool optimal() const { return converged && apart < 0; }
  bool well_determined() const {
    return converged && qp_kkt <= kConverged && left == 0 && ratio >= kIllConditioned && edge < 0;
  }
};

/// Rebuilds a planner's periods (PeriodReplica) and judges its plans: are
/// the two formulations' problems of its period the same, and is the plan
/// the lexicographic optimum of the fixed-timing one (a cold solve)?
class Referee {
 public:
  Referee(const PlannerConfig& cfg, Strategy s) : cfg_(cfg), hierarchy_(hierarchy_of(s)), replica_(cfg) {}

  /// The last period rebuilt.
  const PeriodData& data() const { return replica_.data(); }

  /// The plan `p` of state s: its period rebuilt (the observation o, the
  /// reference v), its problems (over the plan's horizon: the deferrable
  /// stop's may be shorter) compared and solved. A plan that is no solve
  /// of the period (an emergency: the last safe plan followed, a hold or a
  /// stopping plan) is not judged (*judged false), its period rebuilt.
  Judgement judge(const RobotState& s, const CrowdObservation& o, const Vec2& v, const Plan& p, bool* judged) {
    Judgement j;
    PeriodData& data = replica_.prepare(s, o, v);
    *judged = p.status != PlanStatus::EmergencyStop && !p.samples.empty();
    if (!*judged) {
      replica_.published(p);
      return j;
    }
    data.active_horizon = static_cast<int>(p.samples.size()) - 1;
    Hierarchy h = hierarchy_;
    if (h == Hierarchy::TimeMitigation && !data.anyone_in_view()) h = Hierarchy::Plain;
    const PeriodProblems pp(cfg_, h, replica_.slots(), data);
    const ProblemBuilder& fb = pp.fixed;
    const SqpProblem& sp = pp.qp;
    for (int l = 0; l < pp.levels() && j.same_problem; ++l) {
      const LevelDifference d = pp.level(l);
      if (d.same()) continue;
      j.same_problem = false;
      std::ostringstream w;
      w << "level " << l << ": " << d.only_fixed.size() << " terms only in the fixed-timing problem"
        << (d.only_fixed.empty() ? "" : " (" + describe(d.only_fixed.front()) + ")") << ", " << d.only_sqp.size()
        << " only in the QP" << (d.only_sqp.empty() ? "" : " (" + describe(d.only_sqp.front()) + ")")
        << ", weight ratios " << d.min_ratio << " .. " << d.max_ratio << ", " << d.constant_violations
        << " constant rows violated";
      j.difference = w.str();
    }
    const solver::Result& r = cold_.solve(fb.problem());
    j.converged = r.info.status == solver::Status::Solved && r.info.kkt_residual <= kConverged;
    const Conditioning c = conditioning(fb.problem(), r.x);
    j.ratio = c.worst_ratio;
    j.ratio_level = c.worst_level;
    j.left = c.left;
    const Eigen::VectorXd reference = r.x;
    const std::vector<double> opt = level_objective(fb.problem(), reference);
    Eigen::VectorXd xq;
    std::vector<double> qp_objective;
    const solver::Result& rq = cold_.solve(sp.problem());
    j.qp_kkt = rq.info.kkt_residual;
    if (rq.info.status != solver::Status::Solved) j.qp_kkt = solver::kInfinity;
    to_builder_variables(sp, cfg_, rq.x, xq);
    bool qp_worse = false;
    qp_objective = level_objective(fb.problem(), xq);
    j.qp_apart = first_level_apart(qp_objective, opt, &qp_worse);
    if (j.qp_apart >= 0) {
      j.qp_value = qp_objective[static_cast<std::size_t>(j.qp_apart)];
      j.value = opt[static_cast<std::size_t>(j.qp_apart)];
    }
    j.qp_distance = (xq - reference).norm();
    const std::vector<double> mine = level_objective(fb.problem(), builder_variables(p, cfg_, fb.footstep_variables()));
    j.apart = first_level_apart(mine, opt, &j.worse);
    const std::vector<double>* const answers[] = {&opt, &qp_objective, &mine};
    for (const std::vector<double>* f : answers)
      if (j.edge < 0) j.edge = edge_level(*f);
    replica_.published(p);
    return j;
  }

 private:
  PlannerConfig cfg_;
  Hierarchy hierarchy_;
  PeriodReplica replica_;
  solver::LexLsSolver cold_{cfg_.solver};
};

constexpr double kSameData = 1e-9;  // m (and unit normals): two periods' data this close are the same

/// How far apart two periods' data are: the people's positions and
/// linearization normals (m, and unit vectors), the initial states.
inline double data_difference(const PeriodData& a, const PeriodData& b) {
  double d = std::max((a.x0x - b.x0x).cwiseAbs().maxCoeff(), (a.x0y - b.x0y).cwiseAbs().maxCoeff());
  for (std::size_t k = 0; k < std::min(a.people.size(), b.people.size()); ++k) {
    const PredictedPerson &p = a.people[k], &q = b.people[k];
    if (p.active != q.active) return solver::kInfinity;
    if (!p.active) continue;
    d = std::max(d, (p.position - q.position).norm());
    for (std::size_t i = 1; i < std::min(p.normals.size(), q.normals.size()); ++i)
      d = std::max(d, (p.normals[i] - q.normals[i]).norm());
  }
  return d;
}

}  // namespace safewalk::planner::test
