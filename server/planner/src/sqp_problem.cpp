#include "sqp_problem.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::planner {
namespace {

constexpr double kInf = solver::kInfinity;
constexpr int kNumRowGroups = static_cast<int>(RowGroup::Objective) + 1;
// The safe rows of one sample, in build_safe_rows' order: CoP x, CoP y, CoM
// x, CoM y (3 control points x 2 angles each), the step (3 x 2), the jerk
// bound (one per axis), the obstacle (3 points), then 3 per person. The
// terminal rows (capture point x and y, 6 each) follow the last sample.
constexpr int kBoxRows = kTauCoefficients * 2;  // one direction of a box: 3 points x 2 angles
constexpr int kCopComRows = 4 * kBoxRows;
constexpr int kStepRows = kBoxRows;
constexpr int kJerkRows = 2;
constexpr int kPointRows = kTauCoefficients;  // obstacle, one person
constexpr int kSafeRowsPerSample = kCopComRows + kStepRows + kJerkRows + kPointRows;
constexpr int kTerminalRows = 2 * kBoxRows;
constexpr int kRestRows = 4;  // c_dot_N = 0, c_ddot_N = 0, per axis
constexpr int kObjectiveRowsPerSample = 8;  // vel x/y, centre x/y, jerk x/y, duration, heading
constexpr int kCaptureObjectiveRows = 2;
constexpr double kReachMargin = 1e-9;  // m: a person row is left free only when met by more than this
constexpr double kStepFractionEpsilon = 1e-9;  // steps: a sample this close to a step's start is on the new foot
// The heading objective cannot see theta when the CoM velocity is near zero
// or backwards; a row on theta_j - theta_{j-1} (not in the thesis), this
// fraction of the heading weight, keeps the yaws determined there.
constexpr double kTurnRegularization = 0.1;

}  // namespace

SqpProblem::SqpProblem(const PlannerConfig& config, Hierarchy hierarchy, int person_slots)
    : config_(config), hierarchy_(hierarchy) {
  N_ = config.mpc.horizon_samples;
  const int Ns = config.mpc.samples_per_step;
  J_ = (Ns - 1 + N_) / Ns;  // as ProblemBuilder
  P_ = std::max(0, person_slots);
  n_ = 2 * N_ + 3 * J_ + 1;
  pred_ = TimingPrediction(N_, config.robot.omega());
  layout_levels_ = level_layout(hierarchy_, N_, config.crowd.split_uncertainty);
  problem_.num_variables = n_;
  problem_.levels.assign(layout_levels_.size(), solver::Level{});
  tags_.assign(layout_levels_.size(), {});
  for (std::size_t l = 0; l < layout_levels_.size(); ++l) {
    int m = 0;
    for (const RowBlock& b : layout_levels_[l]) m += rows_of(b);
    solver::Level& L = problem_.levels[l];
    L.A = Eigen::MatrixXd::Zero(m, n_);
    L.lb = Eigen::VectorXd::Constant(m, -kInf);
    L.ub = Eigen::VectorXd::Constant(m, kInf);
    tags_[l].resize(m);
  }
  block_place_.assign(static_cast<std::size_t>(kNumRowGroups * (N_ + 1)), BlockPlace{});
  for (std::size_t l = 0; l < layout_levels_.size(); ++l) {
    int row = 0;
    for (const RowBlock& b : layout_levels_[l]) {
      const std::size_t at = static_cast<std::size_t>(static_cast<int>(b.group) * (N_ + 1) + b.sample);
      block_place_[at] = {static_cast<int>(l), row};
      row += rows_of(b);
    }
  }
  stores_.reserve(static_cast<std::size_t>(J_ + 1));  // future_feet() is in [0, J]
  stores_.emplace_back();  // store() is valid before the first build
  problem_.levels[0].x_lb = Eigen::VectorXd::Constant(n_, -kInf);
  problem_.levels[0].x_ub = Eigen::VectorXd::Constant(n_, kInf);
  z_ = Eigen::VectorXd::Zero(n_);
}

int SqpProblem::rows_of(const RowBlock& b) const {
  switch (b.group) {
    case RowGroup::Feasibility:
      return kCopComRows + kStepRows + kTerminalRows + kRestRows + (b.sample == 1 ? 3 * J_ : 0);
    case RowGroup::Obstacle: return kPointRows + kJerkRows;
    case RowGroup::Collision:
    case RowGroup::CollisionMargin: return kPointRows * P_;
    case RowGroup::Objective: return N_ * (kObjectiveRowsPerSample + P_) + kCaptureObjectiveRows + J_;
  }
  return 0;
}

void SqpProblem::fill_safe_input(const PeriodData& d, const SqpBox& box) {
  const auto& R = config_.robot;
  input_.x0x = d.x0x;
  input_.x0y = d.x0y;
  input_.support = d.support;
  input_.tau = box.tau;
  const int Js = layout_.future_feet();
  input_.theta.assign(box.theta.begin(), box.theta.begin() + Js);
  // |theta_j - theta_{j-1}| <= the yaw box's width (7.57h).
  input_.max_relative_rotation = config_.mpc.step_rotation_interval * M_PI / 180.0;
  input_.max_jerk = config_.mpc.max_jerk;
  input_.terminal = true;
  input_.active_horizon = d.active_horizon;
  input_.obstacles = d.obstacles;
  // One entry per slot (fixed sizes: no allocation once the normals are
  // sized), a slot without a person inactive (its rows free).
  input_.people.resize(static_cast<std::size_t>(P_));
  person_of_slot_.assign(static_cast<std::size_t>(P_), -1);
  // With crowd.split_uncertainty (Hierarchy 3) C_i holds the real discs;
  // C'_i adds D_p + D_v t to the same rows (written from them).
  const bool split = config_.crowd.split_uncertainty && hierarchy_ == Hierarchy::TimeMitigation;
  for (int k = 0; k < P_; ++k) {
    SafePerson& m = input_.people[static_cast<std::size_t>(k)];
    m.active = k < static_cast<int>(d.people.size()) && d.people[static_cast<std::size_t>(k)].active;
    if (!m.active) continue;
    const PredictedPerson& p = d.people[static_cast<std::size_t>(k)];
    m.position = p.position;
    m.velocity = p.velocity;
    m.d0 = R.robot_radius + p.radius + config_.crowd.safety_margin + (split ? 0.0 : d.position_uncertainty);
    m.dv = split ? 0.0 : d.velocity_uncertainty;
    m.normals = p.normals;
    person_of_slot_[static_cast<std::size_t>(k)] = k;
  }
}

void SqpProblem::schedule(const PeriodData& d, double phase_tau) {
  const int Ns = config_.mpc.samples_per_step;
  const int elapsed = static_cast<int>(std::floor(d.step_elapsed / phase_tau + Ns * kStepFractionEpsilon));
  layout_ = SafeLayout(N_, Ns, elapsed);
}

void SqpProblem::build(const PeriodData& d, double phase_tau, const SqpBox& box, const Eigen::VectorXd& z) {
  schedule(d, phase_tau);
  box_ = box;
  z_ = z;
  tau_k_ = z(tau_var());
  duration_ = !box.tau.collapsed();
  rotation_ = config_.mpc.step_rotation_interval > 0.0;
  fill_safe_input(d, box);
  store_ = 0;
  while (store_ < stores_.size() && stores_[store_].variables >= 0 &&
         stores_[store_].variables != layout_.num_variables())
    ++store_;
  if (store_ == stores_.size()) stores_.emplace_back();  // a new count (the capacity is reserved)
  store().variables = layout_.num_variables();
  build_safe_rows(config_.robot, layout_, input_, store().rows, store().workspace);
  for (std::size_t l = 0; l < layout_levels_.size(); ++l) {
    LevelWriter c{problem_.levels[l], tags_[l]};
    for (const RowBlock& b : layout_levels_[l]) write_block(b, d, c);
  }
  solver::Level& L0 = problem_.levels[0];
  L0.x_lb(tau_var()) = box.tau.lo;
  L0.x_ub(tau_var()) = box.tau.hi;
  for (int j = 1; j <= J_; ++j) {
    L0.x_lb(theta_var(j)) = box.theta[static_cast<std::size_t>(j - 1)].lo;
    L0.x_ub(theta_var(j)) = box.theta[static_cast<std::size_t>(j - 1)].hi;
  }
}

void SqpProblem::write_block(const RowBlock& b, const PeriodData& d, LevelWriter& c) const {
  switch (b.group) {
    case RowGroup::Feasibility: write_feasibility(b.sample, d, c); break;
    case RowGroup::Obstacle: write_obstacle(b.sample, c); break;
    case RowGroup::Collision: write_collision(b.sample, false, d, c); break;
    case RowGroup::CollisionMargin: write_collision(b.sample, true, d, c); break;
    case RowGroup::Objective: write_objectives(d, c); break;
  }
}

// Copies safe rows first..first+count-1 (their columns moved to z's layout).
void SqpProblem::copy_safe(LevelWriter& c, int first, int count, RowKind kind, int sample, int slot) const {
  const int Js = layout_.future_feet();
  for (int k = 0; k < count; ++k) {
    const int s = first + k;
    const int r = c.begin(kind, sample, slot);
    c.L.A.row(r).head(2 * N_) = store().rows.A.row(s).head(2 * N_);
    for (int axis = 0; axis < 2; ++axis)
      for (int j = 1; j <= Js; ++j) c.L.A(r, foot_var(j, axis)) = store().rows.A(s, 2 * N_ + axis * Js + (j - 1));
    c.L.lb(r) = store().rows.lb(s);
    c.L.ub(r) = store().rows.ub(s);
  }
}

void SqpProblem::start(Affine& r) const {
  r.coef.setZero(n_);
  r.constant = 0.0;
}

void SqpProblem::put(LevelWriter& c, const Affine& a, double lb, double ub, RowKind kind, int sample, int slot) const {
  const int r = c.begin(kind, sample, slot);
  c.L.A.row(r) = a.coef;
  c.L.lb(r) = lb - a.constant;
  c.L.ub(r) = ub - a.constant;
}

void SqpProblem::add_output(Affine& r, const TauPolynomials& q, int i, int axis, double w) const {
  const AxisState& x0 = axis == 0 ? input_.x0x : input_.x0y;
  const auto a_k = z_.segment(axis * N_, N_);
  double power = 1.0, slope = 0.0;  // tau_k^k, d/dtau at the iterate
  for (int k = 0; k < kTauCoefficients; ++k) {
    r.coef.segment(axis * N_, N_) += (w * power) * q.G[k].row(i);
    r.constant += w * power * q.F[k].row(i).dot(x0);
    if (k > 0) slope += k * (power / tau_k_) * (q.F[k].row(i).dot(x0) + q.G[k].row(i).dot(a_k));
    power *= tau_k_;
  }
  // First order in tau around the iterate (exact in a at tau_k).
  r.coef(tau_var()) += w * slope;
  r.constant -= w * slope * tau_k_;
}

void SqpProblem::add_foot(Affine& r, int j, int axis, double w) const {
  if (j == 0) {
    r.constant += w * input_.support.position(axis);
    return;
  }
  r.coef(foot_var(j, axis)) += w;
  if (j > layout_.future_feet()) return;
  const double share = w / layout_.samples_on(j);
  for (int i = 1; i <= N_; ++i)
    if (layout_.foot_at(i) == j) add_output(r, pred_.cop, i, axis, share);
}

// F_i: the robot's rows at sample i (the safe CoP, CoM region and step
// rows; the capture point and the rest rows at the end of the active
// horizon), and at i = 1 the footstep pins and the relative rotations.
void SqpProblem::write_feasibility(int i, const PeriodData& d, LevelWriter& c) const {
  const int first = (i - 1) * (kSafeRowsPerSample + kPointRows * static_cast<int>(input_.people.size()));
  copy_safe(c, first, kBoxRows, RowKind::CopX, i, 0);
  copy_safe(c, first + kBoxRows, kBoxRows, RowKind::CopY, i, 0);
  copy_safe(c, first + 2 * kBoxRows, kBoxRows, RowKind::ComX, i, 0);
  copy_safe(c, first + 3 * kBoxRows, kBoxRows, RowKind::ComY, i, 0);
  copy_safe(c, first + kCopComRows, kStepRows, RowKind::Step, i, 0);
  const bool end = i == d.active_horizon;
  const int terminal = N_ * (kSafeRowsPerSample + kPointRows * static_cast<int>(input_.people.size()));
  for (int k = 0; k < kTerminalRows; ++k) {
    const RowKind kind = k < kBoxRows ? RowKind::TermX : RowKind::TermY;
    if (end) copy_safe(c, terminal + k, 1, kind, i, 0);
    else c.begin(kind, i, 0);
  }
  // The rest state at the end: exact at the iterate's tau (a point box then).
  const bool rest =
      end && ((config_.mpc.terminal_rest && hierarchy_ != Hierarchy::Plain) || d.stopping);
  Affine& a = scratch_;
  for (int axis = 0; axis < 2; ++axis) {
    const RowKind kv = axis == 0 ? RowKind::RestX : RowKind::RestY;
    const RowKind ka = axis == 0 ? RowKind::RestAccX : RowKind::RestAccY;
    if (!rest) {
      c.begin(kv, i, 0);
      c.begin(ka, i, 0);
      continue;
    }
    start(a);
    add_output(a, pred_.vel, i, axis, 1.0);
    put(c, a, 0.0, 0.0, kv, i, 0);
    start(a);
    add_output(a, pred_.acc, i, axis, 1.0);
    put(c, a, 0.0, 0.0, ka, i, 0);
  }
  if (i != 1) return;
  // The feet that do not start within the active horizon: pinned to 0 (as ProblemBuilder).
  const int used = std::min(layout_.future_feet(), layout_.foot_at(d.active_horizon));
  for (int j = 1; j <= J_; ++j)
    for (int axis = 0; axis < 2; ++axis) {
      if (j <= used) {
        c.begin(axis == 0 ? RowKind::UnusedX : RowKind::UnusedY, 0, j);
        continue;
      }
      start(a);
      add_foot(a, j, axis, 1.0);
      put(c, a, 0.0, 0.0, axis == 0 ? RowKind::UnusedX : RowKind::UnusedY, 0, j);
    }
  // (7.57h) |theta_j - theta_{j-1}| <= the relative rotation, for the feet in the horizon.
  for (int j = 1; j <= J_; ++j) {
    const int r = c.begin(RowKind::Step, 0, j);
    if (!rotation_ || j > layout_.future_feet()) continue;
    c.L.A(r, theta_var(j)) = 1.0;
    double constant = 0.0;
    if (j > 1) c.L.A(r, theta_var(j - 1)) = -1.0;
    else constant = -input_.support.theta;
    c.L.lb(r) = -input_.max_relative_rotation - constant;
    c.L.ub(r) = input_.max_relative_rotation - constant;
  }
}

// O_i: the obstacle's control points, and the jerk bound (hard in every hierarchy).
void SqpProblem::write_obstacle(int i, LevelWriter& c) const {
  const int first = (i - 1) * (kSafeRowsPerSample + kPointRows * static_cast<int>(input_.people.size()));
  copy_safe(c, first + kCopComRows + kStepRows + kJerkRows, kPointRows, RowKind::Obstacle, i, 0);
  copy_safe(c, first + kCopComRows + kStepRows, kJerkRows, RowKind::JerkX, i, 0);
}

// The person's row can be active for no reachable CoM (the CoM no faster
// than mpc.reach_speed) at either end of the tau box, hence at none inside
// (the margin is linear in tau): left free, as ProblemBuilder does.
bool SqpProblem::out_of_reach(const PeriodData& d, const PredictedPerson& p, int i, double D, double dv) const {
  if (config_.mpc.reach_speed <= 0.0) return false;
  const Vec2 c0(d.x0x(0), d.x0y(0));
  const Vec2& n = p.normals[static_cast<std::size_t>(i)];
  for (const double tau : {box_.tau.lo, box_.tau.hi}) {
    const double t = i * tau;
    if (n.dot(c0 - (p.position + t * p.velocity)) - config_.mpc.reach_speed * t <= D + dv * t + kReachMargin)
      return false;
  }
  return true;
}

// C_i (margin = false) or C'_i (margin = true): 3 control points per slot.
void SqpProblem::write_collision(int i, bool margin, const PeriodData& d, LevelWriter& c) const {
  const int first = (i - 1) * (kSafeRowsPerSample + kPointRows * static_cast<int>(input_.people.size())) +
                    kSafeRowsPerSample;
  const Eigen::Matrix3d M = bernstein_matrix(box_.tau);
  const RowKind kind = margin ? RowKind::PersonMargin : RowKind::Person;
  for (int k = 0; k < P_; ++k) {
    const int s = person_of_slot_[static_cast<std::size_t>(k)];
    const bool in_horizon = i <= d.active_horizon;
    if (s < 0 || !in_horizon) {
      for (int p = 0; p < kPointRows; ++p) c.begin(kind, i, k);
      continue;
    }
    const PredictedPerson& person = d.people[static_cast<std::size_t>(k)];
    const SafePerson& m = input_.people[static_cast<std::size_t>(s)];
    // The margin rows: the disc grown by D_p + D_v t (C.7, 7.37).
    const double extra_d0 = margin ? d.position_uncertainty : 0.0;
    const double extra_dv = margin ? d.velocity_uncertainty : 0.0;
    if (out_of_reach(d, person, i, m.d0 + extra_d0, m.dv + extra_dv)) {
      for (int p = 0; p < kPointRows; ++p) c.begin(kind, i, k);
      continue;
    }
    for (int p = 0; p < kPointRows; ++p) {
      const int row = first + kPointRows * s + p;
      copy_safe(c, row, 1, kind, i, k);
      if (store().rows.lb(row) > -kInf) c.L.lb(c.r - 1) += extra_d0 + extra_dv * i * M(p, 1);
    }
  }
}

// J: (7.55) at the iterate, Gauss-Newton; then (7.51), the yaw smoothing.
void SqpProblem::write_objectives(const PeriodData& d, LevelWriter& c) const {
  const auto& W = config_.weights;
  const double wv = std::sqrt(W.velocity), wc = std::sqrt(W.cop_centre), wj = std::sqrt(W.jerk);
  const double wf = std::sqrt(W.comfort), wcp = std::sqrt(W.capture_point);
  const double wd = std::sqrt(W.duration), wh = std::sqrt(W.heading);
  const double tau_ref = config_.mpc.tau;
  const int Na = d.active_horizon;
  Affine& a = scratch_;
  for (int s = 1; s <= N_; ++s) {
    const bool active = s <= Na;
    const int j = layout_.foot_at(s);
    for (int axis = 0; axis < 2; ++axis) {
      const RowKind kv = axis == 0 ? RowKind::VelX : RowKind::VelY;
      if (active) {
        start(a);
        add_output(a, pred_.vel, s, axis, wv);
        put(c, a, wv * d.velocity_ref[static_cast<std::size_t>(s)](axis),
            wv * d.velocity_ref[static_cast<std::size_t>(s)](axis), kv, s, 0);
      } else {
        c.begin(kv, s, 0);
      }
      const RowKind kc = axis == 0 ? RowKind::CentreX : RowKind::CentreY;
      if (active) {
        start(a);
        add_output(a, pred_.cop, s, axis, wc);
        add_foot(a, j, axis, -wc);
        put(c, a, 0.0, 0.0, kc, s, 0);
      } else {
        c.begin(kc, s, 0);
      }
      // jerk (a_s - a_{s-1}) / tau = 0 on every sample, first order in tau
      start(a);
      const auto a_k = z_.segment(axis * N_, N_);
      const double prev_k = s > 1 ? a_k(s - 2) : (axis == 0 ? input_.x0x : input_.x0y)(2);
      a.coef(acc_var(s, axis)) = wj / tau_k_;
      if (s > 1) a.coef(acc_var(s - 1, axis)) = -wj / tau_k_;
      else a.constant = -wj * prev_k / tau_k_;
      const double slope = -wj * (a_k(s - 1) - prev_k) / (tau_k_ * tau_k_);
      a.coef(tau_var()) += slope;
      a.constant -= slope * tau_k_;
      put(c, a, 0.0, 0.0, axis == 0 ? RowKind::JerkX : RowKind::JerkY, s, 0);
    }
    // comfort: n . (c_s - m_s(tau)) >= d_ref per person (soft)
    for (int k = 0; k < P_; ++k) {
      const bool person = active && W.comfort > 0.0 && k < static_cast<int>(d.people.size()) &&
                          d.people[static_cast<std::size_t>(k)].active;
      if (!person || out_of_reach(d, d.people[static_cast<std::size_t>(k)], s, config_.crowd.comfort_distance, 0.0)) {
        c.begin(RowKind::Comfort, s, k);
        continue;
      }
      const PredictedPerson& p = d.people[static_cast<std::size_t>(k)];
      const Vec2& n = p.normals[static_cast<std::size_t>(s)];
      start(a);
      add_output(a, pred_.pos, s, 0, wf * n.x());
      add_output(a, pred_.pos, s, 1, wf * n.y());
      a.constant -= wf * n.dot(p.position);
      a.coef(tau_var()) -= wf * s * n.dot(p.velocity);
      put(c, a, wf * config_.crowd.comfort_distance, kInf, RowKind::Comfort, s, k);
    }
    // duration: (tau - tau_ref) / tau_ref (the box is a point: constant, left out)
    int r = c.begin(RowKind::VelX, s, 1);
    if (duration_) {
      c.L.A(r, tau_var()) = wd / tau_ref;
      c.L.lb(r) = c.L.ub(r) = wd;
    }
    // heading: cos(theta_j) c_dot^y_s - sin(theta_j) c_dot^x_s on the samples of step j >= 1
    if (rotation_ && active && j >= 1) {
      const double th = z_(theta_var(j));
      const double vx = pred_.vel.value(s, input_.x0x, z_.segment(0, N_), tau_k_);
      const double vy = pred_.vel.value(s, input_.x0y, z_.segment(N_, N_), tau_k_);
      const double slope = -std::sin(th) * vy - std::cos(th) * vx;
      start(a);
      add_output(a, pred_.vel, s, 1, wh * std::cos(th));
      add_output(a, pred_.vel, s, 0, -wh * std::sin(th));
      a.coef(theta_var(j)) += wh * slope;
      a.constant -= wh * slope * th;
      put(c, a, 0.0, 0.0, RowKind::VelY, s, 1);
    } else {
      c.begin(RowKind::VelY, s, 1);
    }
  }
  // (7.51) p_N = xi_N at the end of the active horizon.
  for (int axis = 0; axis < 2; ++axis) {
    start(a);
    add_output(a, pred_.cop, Na, axis, wcp);
    add_output(a, pred_.cp, Na, axis, -wcp);
    put(c, a, 0.0, 0.0, axis == 0 ? RowKind::CpX : RowKind::CpY, Na, 0);
  }
  // the yaw smoothing theta_j = theta_{j-1}
  for (int j = 1; j <= J_; ++j) {
    const int r = c.begin(RowKind::Step, 0, j);
    if (!rotation_) continue;
    const double w = kTurnRegularization * wh;
    c.L.A(r, theta_var(j)) = w;
    if (j > 1) c.L.A(r, theta_var(j - 1)) = -w;
    c.L.lb(r) = c.L.ub(r) = j > 1 ? 0.0 : w * input_.support.theta;
  }
}

void SqpProblem::shift_active_set(const solver::ActiveSet& from, int shift, solver::ActiveSet& to) const {
  to = from;
  if (shift <= 0 || from.rows.size() != layout_levels_.size()) return;
  for (std::size_t l = 0; l < layout_levels_.size(); ++l)
    if (static_cast<int>(from.rows[l].size()) != problem_.levels[l].A.rows()) return;
  for (std::size_t l = 0; l < layout_levels_.size(); ++l)
    for (const RowBlock& b : layout_levels_[l]) {
      if (b.group == RowGroup::Objective) continue;
      const RowBlock source{b.group, std::min(b.sample + shift, N_)};
      if (source.sample == b.sample) continue;
      const BlockPlace& at = block_place_[static_cast<std::size_t>(static_cast<int>(b.group) * (N_ + 1) + b.sample)];
      const BlockPlace& src =
          block_place_[static_cast<std::size_t>(static_cast<int>(b.group) * (N_ + 1) + source.sample)];
      const int count = std::min(rows_of(b), rows_of(source));
      for (int o = 0; o < count; ++o)
        to.rows[l][static_cast<std::size_t>(at.row + o)] =
            from.rows[static_cast<std::size_t>(src.level)][static_cast<std::size_t>(src.row + o)];
    }
}

void SqpProblem::violated_set(const solver::Problem& qp, const Eigen::VectorXd& x, solver::ActiveSet& set) {
  start_set(qp, x, nullptr, 0.0, set);
}

void SqpProblem::start_set(const solver::Problem& qp, const Eigen::VectorXd& x, const solver::ActiveSet* guess,
                           double feasibility_tolerance, solver::ActiveSet& set) {
  using solver::Bound;
  // The solver's start of a row (solver::start_bound, with its tolerance).
  const auto state = [&](double v, double lb, double ub, double norm, Bound g) {
    return solver::start_bound(v, lb, ub, solver::row_tolerance(feasibility_tolerance, norm, lb, ub), g);
  };
  const auto guessed = [&](const std::vector<std::vector<Bound>>* g, std::size_t l, int k) {
    return g && l < g->size() && static_cast<std::size_t>(k) < (*g)[l].size() ? (*g)[l][static_cast<std::size_t>(k)]
                                                                              : Bound::Inactive;
  };
  set.rows.resize(qp.levels.size());
  set.bounds.resize(qp.levels.size());
  for (std::size_t l = 0; l < qp.levels.size(); ++l) {
    const solver::Level& L = qp.levels[l];
    set.rows[l].resize(static_cast<std::size_t>(L.A.rows()));
    for (int r = 0; r < L.A.rows(); ++r)
      set.rows[l][static_cast<std::size_t>(r)] = state(L.A.row(r).dot(x), L.lb(r), L.ub(r), L.A.row(r).norm(),
                                                       guessed(guess ? &guess->rows : nullptr, l, r));
    set.bounds[l].resize(static_cast<std::size_t>(L.x_lb.size()));
    for (int k = 0; k < L.x_lb.size(); ++k)
      set.bounds[l][static_cast<std::size_t>(k)] =
          state(x(k), L.x_lb(k), L.x_ub(k), 1.0, guessed(guess ? &guess->bounds : nullptr, l, k));
  }
}

void SqpProblem::shift_point(const Eigen::VectorXd& from, int shift, int foot_shift, const std::vector<Vec2>& feet,
                             Eigen::VectorXd& to) const {
  to = from;
  if (shift <= 0 || from.size() != n_) return;
  for (int axis = 0; axis < 2; ++axis)
    for (int i = 1; i <= N_; ++i) to(acc_var(i, axis)) = from(acc_var(std::min(i + shift, N_), axis));
  for (int j = 1; j <= J_; ++j) {
    const int old = std::min(j + std::max(foot_shift, 0), J_);
    to(theta_var(j)) = from(theta_var(old));
    to(foot_var(j, 0)) = to(foot_var(j, 1)) = 0.0;
  }
  for (int j = 1; j <= J_; ++j) {
    const int old = std::min(j + std::max(foot_shift, 0), J_);
    const Vec2 centroid = foot(to, j);  // s0_j = 0: the CoP centroid alone
    to(foot_var(j, 0)) = feet[static_cast<std::size_t>(old)].x() - centroid.x();
    to(foot_var(j, 1)) = feet[static_cast<std::size_t>(old)].y() - centroid.y();
  }
}

double SqpProblem::level_violation(const Eigen::VectorXd& z, int level) const {
  const solver::Level& L = problem_.levels[static_cast<std::size_t>(level)];
  double worst = 0.0;
  for (int r = 0; r < L.A.rows(); ++r) {
    const double v = L.A.row(r).dot(z);
    worst = std::max({worst, L.lb(r) - v, v - L.ub(r)});
  }
  for (int k = 0; k < L.x_lb.size(); ++k) worst = std::max({worst, L.x_lb(k) - z(k), z(k) - L.x_ub(k)});
  return worst;
}

Vec2 SqpProblem::foot(const Eigen::VectorXd& z, int j) const {
  if (j == 0) return input_.support.position;
  Vec2 s(z(foot_var(j, 0)), z(foot_var(j, 1)));
  if (j > layout_.future_feet()) return s;
  const double tau = z(tau_var());
  const int count = layout_.samples_on(j);
  for (int i = 1; i <= N_; ++i)
    if (layout_.foot_at(i) == j)
      s += Vec2(pred_.cop.value(i, input_.x0x, z.segment(0, N_), tau),
                pred_.cop.value(i, input_.x0y, z.segment(N_, N_), tau)) /
           count;
  return s;
}

void SqpProblem::fixed_timing(const Eigen::VectorXd& z, Eigen::VectorXd& out) const {
  out.setZero(2 * N_ + 2 * J_);
  const double tau = z(tau_var());
  for (int axis = 0; axis < 2; ++axis) {
    double prev = (axis == 0 ? input_.x0x : input_.x0y)(2);
    for (int i = 1; i <= N_; ++i) {
      const double a = z(acc_var(i, axis));
      out(axis * N_ + (i - 1)) = (a - prev) / tau;
      prev = a;
    }
  }
  for (int j = 1; j <= J_; ++j) {
    const Vec2 s = foot(z, j);
    out(2 * N_ + (j - 1)) = s.x();
    out(2 * N_ + J_ + (j - 1)) = s.y();
  }
}

double SqpProblem::nonlinear_violation(const Eigen::VectorXd& z) const {
  const int Js = layout_.future_feet();
  Eigen::VectorXd& x = violation_x_;
  x.resize(layout_.num_variables());
  x.head(2 * N_) = z.head(2 * N_);
  std::vector<double>& theta = violation_theta_;
  theta.resize(static_cast<std::size_t>(Js));
  for (int j = 1; j <= Js; ++j) {
    for (int axis = 0; axis < 2; ++axis) x(layout_.foot_var(j, axis)) = z(foot_var(j, axis));
    theta[static_cast<std::size_t>(j - 1)] = z(theta_var(j));
  }
  return planner::nonlinear_violation(config_.robot, layout_, input_, x, z(tau_var()), theta, store().workspace);
}

}  // namespace safewalk::planner
