#include "problem.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::planner {
namespace {
constexpr double kInf = solver::kInfinity;
constexpr int kFeasibilityRows = 11;  // cop x/y, com x/y, step, terminal x/y, rest vel x/y, rest acc x/y
constexpr int kObjectiveRowsPerSample = 6;  // vel x/y, centre x/y, jerk x/y
constexpr int kCaptureObjectiveRows = 2;    // p_N = xi_N (7.51), x and y
constexpr double kReachMargin = 1e-9;          // m: a person row is left free only when met by more than this
constexpr double kStepFractionEpsilon = 1e-9;  // steps: a sample this close to a step's start is on the new foot
constexpr double kConstraintWeight = 1.0;   // weight of a halfspace row that is a constraint (unscaled)
// Feet alternate from the support foot (j = 0).
Side side_of_foot(int j, Side support) { return (j % 2 == 0) ? support : other(support); }
static_assert(row_kind_after(RowKind::CopX, kFeasibilityRows - 1) == RowKind::RestAccY,
              "the feasibility rows of a sample are the kinds CopX .. RestAccY");
}  // namespace

Hierarchy hierarchy_of(Strategy s) {
  switch (s) {
    case Strategy::EmergencyStop:
    case Strategy::DeferrableStop: return Hierarchy::PassiveSafety;
    case Strategy::Mitigation: return Hierarchy::TimeMitigation;
    case Strategy::MitigationRelaxed: return Hierarchy::Relaxed;
    case Strategy::CollisionFirst: return Hierarchy::CollisionFirst;
  }
  return Hierarchy::TimeMitigation;
}

ProblemBuilder::ProblemBuilder(const PlannerConfig& config, Hierarchy hierarchy, int person_slots)
    : config_(config), hierarchy_(hierarchy) {
  N_ = config.mpc.horizon_samples;
  const int Ns = config.mpc.samples_per_step;
  // Largest foot index over samples 1..N for a phase in [0, (Ns-1) tau].
  J_ = (Ns - 1 + N_) / Ns;
  P_ = std::max(0, person_slots);
  n_ = 2 * N_ + 2 * J_;
  pred_ = Prediction(N_, config.mpc.tau, config.robot.omega());

  lay_out_levels();
  allocate_levels();
}

void ProblemBuilder::set_tau(double tau) {
  config_.mpc.tau = tau;
  pred_.set_tau(tau);
}

std::vector<std::vector<RowBlock>> level_layout(Hierarchy h, int N, bool split_uncertainty) {
  using Group = RowGroup;
  using Block = RowBlock;
  auto F = [](int i) { return Block{Group::Feasibility, i}; };
  auto O = [](int i) { return Block{Group::Obstacle, i}; };
  auto C = [](int i) { return Block{Group::Collision, i}; };
  auto Cm = [](int i) { return Block{Group::CollisionMargin, i}; };
  const Block objectives{Group::Objective, 0};
  std::vector<std::vector<Block>> layout;
  switch (h) {
    case Hierarchy::PassiveSafety: {
      std::vector<Block> hard;
      for (int i = 1; i <= N; ++i) hard.insert(hard.end(), {F(i), O(i), C(i)});
      layout.push_back(hard);
      layout.push_back({objectives});
      break;
    }
    case Hierarchy::TimeMitigation: {
      std::vector<Block> hard;
      for (int i = 1; i <= N; ++i) hard.insert(hard.end(), {F(i), O(i)});
      layout.push_back(hard);
      for (int i = 1; i <= N; ++i) layout.push_back({C(i)});
      if (split_uncertainty)
        for (int i = 1; i <= N; ++i) layout.push_back({Cm(i)});
      layout.push_back({objectives});
      break;
    }
    case Hierarchy::Relaxed: {
      std::vector<Block> first{F(1), C(1)};
      for (int i = 1; i <= N; ++i) first.push_back(O(i));
      layout.push_back(first);
      for (int i = 2; i <= N; ++i) layout.push_back({F(i), C(i)});
      layout.push_back({objectives});
      break;
    }
    case Hierarchy::Plain: {
      std::vector<Block> hard;
      for (int i = 1; i <= N; ++i) hard.insert(hard.end(), {F(i), O(i)});
      layout.push_back(hard);
      layout.push_back({objectives});
      break;
    }
    case Hierarchy::CollisionFirst: {
      std::vector<Block> first;
      for (int i = 1; i <= N; ++i) first.insert(first.end(), {C(i), O(i)});
      layout.push_back(first);
      for (int i = 1; i <= N; ++i) layout.push_back({F(i)});
      layout.push_back({objectives});
      break;
    }
  }
  return layout;
}

// The blocks of each level, in the order of the hierarchy (see problem.hpp).
void ProblemBuilder::lay_out_levels() { layout_ = level_layout(hierarchy_, N_, config_.crowd.split_uncertainty); }

// Sizes every level for its blocks (rows free until build()) and writes the
// jerk bounds.
void ProblemBuilder::allocate_levels() {
  problem_.num_variables = n_;
  problem_.levels.assign(layout_.size(), solver::Level{});
  tags_.assign(layout_.size(), {});
  // Jerk bounds (7.58h), hard: simple bounds of the first level.
  if (config_.mpc.max_jerk > 0.0) {
    const double bound = config_.mpc.max_jerk / config_.mpc.jerk_unit;
    solver::Level& L0 = problem_.levels[0];
    L0.x_lb = Eigen::VectorXd::Constant(n_, -kInf);
    L0.x_ub = Eigen::VectorXd::Constant(n_, kInf);
    L0.x_lb.head(2 * N_).setConstant(-bound);
    L0.x_ub.head(2 * N_).setConstant(bound);
  }
  int largest = 0;
  for (std::size_t l = 0; l < layout_.size(); ++l) {
    int m = 0;
    for (const Block& b : layout_[l]) m += rows_of(b);
    solver::Level& L = problem_.levels[l];
    L.A = Eigen::MatrixXd::Zero(m, n_);
    L.lb = Eigen::VectorXd::Constant(m, -kInf);
    L.ub = Eigen::VectorXd::Constant(m, kInf);
    tags_[l].resize(m);
    largest = std::max(largest, m);
  }
  ax_ = Eigen::VectorXd::Zero(largest);
}

int ProblemBuilder::rows_of(const Block& b) const {
  switch (b.group) {
    case Group::Feasibility: return kFeasibilityRows + (b.sample == 1 ? 2 * J_ : 0);
    case Group::Obstacle: return 1;
    case Group::Collision: return P_;
    case Group::CollisionMargin: return P_;
    case Group::Objective: return N_ * (kObjectiveRowsPerSample + P_) + kCaptureObjectiveRows;
  }
  return 0;
}

// A person row n.(c_i - m_i) >= D (n fixed) can only be active if some
// reachable CoM violates it. The CoM is no faster than mpc.reach_speed, so
// c_i is in ball(c_0, reach_speed t) and min n.(c_i - m_i) over that ball is
// n.(c_0 - m_i) - reach_speed t: when that exceeds D the row is met by every
// reachable c_i and is left free (an exact pruning, given the speed bound).
bool ProblemBuilder::out_of_reach(const PeriodData& d, const Vec2& m, const Vec2& n, double D, double t) const {
  if (config_.mpc.reach_speed <= 0.0) return false;
  const Vec2 c0(d.x0x(0), d.x0y(0));
  return n.dot(c0 - m) - config_.mpc.reach_speed * t > D + kReachMargin;
}

int ProblemBuilder::foot_at(int i, double step_elapsed) const {
  const double T = config_.mpc.step_duration();
  const int j = static_cast<int>(std::floor((step_elapsed + i * config_.mpc.tau) / T + kStepFractionEpsilon));
  return std::clamp(j, 0, J_);
}

int ProblemBuilder::footsteps_used(double step_elapsed) const { return foot_at(N_, step_elapsed); }

int ProblemBuilder::collision_level(int i) const {
  if (hierarchy_ == Hierarchy::TimeMitigation) return i;       // levels 1..N
  if (hierarchy_ == Hierarchy::Relaxed) return i == 1 ? 0 : i - 1;
  return -1;
}

int LevelWriter::begin(RowKind kind, int sample, int slot) {
  L.A.row(r).setZero();
  L.lb(r) = -kInf;
  L.ub(r) = kInf;
  tags[r] = RowTag{static_cast<std::int16_t>(sample), kind, static_cast<std::int16_t>(slot)};
  return r++;
}

void write_halfspace_row(const Prediction& P, const AxisState& x0x, const AxisState& x0y, int i, const Vec2& n,
                         double offset, double weight, solver::Level& L, int row) {
  const int N = P.N;
  L.A.block(row, 0, 1, N) = weight * n.x() * P.G_pos.row(i);
  L.A.block(row, N, 1, N) = weight * n.y() * P.G_pos.row(i);
  const double constant = n.x() * P.F_pos.row(i).dot(x0x) + n.y() * P.F_pos.row(i).dot(x0y);
  L.lb(row) = weight * (offset - constant);
}

void ProblemBuilder::build(const PeriodData& data) {
  const double unit = config_.mpc.jerk_unit;
  for (std::size_t l = 0; l < layout_.size(); ++l) {
    solver::Level& L = problem_.levels[l];
    RowWriter w{L, tags_[l]};
    for (const Block& b : layout_[l]) write_block(b, data, w);
    if (unit != 1.0) L.A.leftCols(2 * N_) *= unit;  // rows are written in m/s^3
  }
}

void ProblemBuilder::physical(const Eigen::VectorXd& x, Eigen::VectorXd& out) const {
  out = x;
  out.head(2 * N_) *= config_.mpc.jerk_unit;
}

// Writes the rows_of(b) rows of one block at the writer's position.
void ProblemBuilder::write_block(const Block& b, const PeriodData& d, RowWriter& w) const {
  switch (b.group) {
    case Group::Feasibility: write_feasibility(b.sample, d, w); break;
    case Group::Obstacle: write_obstacle(b.sample, d, w); break;
    case Group::Collision: write_collision(b.sample, false, d, w); break;
    case Group::CollisionMargin: write_collision(b.sample, true, d, w); break;
    case Group::Objective: write_objectives(d, w); break;
  }
}

// F_i: the robot's own rows at sample i, and at i = 1 the pins of the
// footsteps that do not start within the horizon.
void ProblemBuilder::write_feasibility(int i, const PeriodData& d, RowWriter& w) const {
  const auto& R = config_.robot;
  const int j = foot_at(i, d.step_elapsed);
  if (!in_horizon(i, d)) {
    for (int k = 0; k < kFeasibilityRows; ++k) w.begin(row_kind_after(RowKind::CopX, k), i, 0);
  } else {
    const double ct = std::cos(d.support.theta), st = std::sin(d.support.theta);
    const double hl = 0.5 * R.foot_length, hw = 0.5 * R.foot_width;
    // (7.11a) CoP in the support foot, in the foot frame.
    write_foot_frame_row(RowKind::CopX, i, pred_.F_cop, pred_.G_cop, j, ct, st, -hl, hl, d, w);
    write_foot_frame_row(RowKind::CopY, i, pred_.F_cop, pred_.G_cop, j, -st, ct, -hw, hw, d, w);
    // (7.11b) CoM in the kinematic region: inward of the support foot.
    const bool left = side_of_foot(j, d.support.side) == Side::Left;
    write_foot_frame_row(RowKind::ComX, i, pred_.F_pos, pred_.G_pos, j, ct, st, -0.5 * R.stride_L, 0.5 * R.stride_L,
                         d, w);
    write_foot_frame_row(RowKind::ComY, i, pred_.F_pos, pred_.G_pos, j, -st, ct, left ? -R.stride_W : 0.0,
                         left ? 0.0 : R.stride_W, d, w);
    write_step_row(i, j, d, w);
    write_terminal(i, j, d, w);
  }
  if (i == 1) write_footstep_pins(d, w);
}

// Row: (ca, sa) . (q_i - s_j) in [lo, hi], q_i = F[i] x0 + G[i] U per axis,
// s_j the foot on the ground (j = 0: the fixed support foot).
void ProblemBuilder::write_foot_frame_row(RowKind kind, int i, const Eigen::MatrixXd& F, const Eigen::MatrixXd& G,
                                          int j, double ca, double sa, double lo, double hi, const PeriodData& d,
                                          RowWriter& w) const {
  const int N = N_;
  const Vec2 s0 = d.support.position;
  solver::Level& L = w.L;
  const int row = w.begin(kind, i, 0);
  L.A.block(row, 0, 1, N) = ca * G.row(i);
  L.A.block(row, N, 1, N) = sa * G.row(i);
  double constant = ca * F.row(i).dot(d.x0x) + sa * F.row(i).dot(d.x0y);
  if (j == 0) {
    constant -= ca * s0.x() + sa * s0.y();
  } else {
    L.A(row, step_var(j, 0)) -= ca;
    L.A(row, step_var(j, 1)) -= sa;
  }
  L.lb(row) = lo - constant;
  L.ub(row) = hi - constant;
}

// (7.11c) the step that starts at sample i: on the other side of the
// previous foot, at least w + d0 away laterally (previous foot frame). Free
// at the samples where no step starts.
void ProblemBuilder::write_step_row(int i, int j, const PeriodData& d, RowWriter& w) const {
  const auto& R = config_.robot;
  const double ct = std::cos(d.support.theta), st = std::sin(d.support.theta);
  const Vec2 s0 = d.support.position;
  solver::Level& L = w.L;
  const int row = w.begin(RowKind::Step, i, 0);
  if (j < 1 || foot_at(i - 1, d.step_elapsed) != j - 1) return;
  L.A(row, step_var(j, 0)) = -st;
  L.A(row, step_var(j, 1)) = ct;
  double constant = 0.0;
  if (j - 1 == 0) constant = -(-st * s0.x() + ct * s0.y());
  else {
    L.A(row, step_var(j - 1, 0)) += st;
    L.A(row, step_var(j - 1, 1)) -= ct;
  }
  const double gap = R.foot_width + R.d0;
  if (side_of_foot(j - 1, d.support.side) == Side::Left) L.ub(row) = -gap - constant;
  else L.lb(row) = gap - constant;
}

// The terminal rows of F_i, written (not free) at the end of the active
// horizon only: (7.54) the capture point in the last foot, and "stop at the
// end" (x_N in T_Omega) as a rest state (an equilibrium: c_dot_N = c_ddot_N
// = 0, so the CoP is under the CoM, in the foot). (7.54) alone leaves the
// CoM accelerating at N, which a robot that then stands still may not be
// able to catch. Every hierarchy of chapter 4 has the stop with the
// feasibility of x_N: Hierarchy 1 and 3 in their first level, 4 at level N,
// 5 at level N+1. With nobody in view (Plain) the robot walks as in chapter
// 7, capturable at N (7.54) without the rest state (the rest rows would
// double the period, 0.15 -> 0.30 ms); the way to rest of such a plan is its
// stopping continuation, solved apart (planner.cpp, add_continuation).
void ProblemBuilder::write_terminal(int i, int j, const PeriodData& d, RowWriter& w) const {
  const auto& R = config_.robot;
  const int N = N_;
  solver::Level& L = w.L;
  if (i == d.active_horizon) {
    const double ct = std::cos(d.support.theta), st = std::sin(d.support.theta);
    const double hl = 0.5 * R.foot_length, hw = 0.5 * R.foot_width;
    write_foot_frame_row(RowKind::TermX, i, pred_.F_cp, pred_.G_cp, j, ct, st, -hl, hl, d, w);
    write_foot_frame_row(RowKind::TermY, i, pred_.F_cp, pred_.G_cp, j, -st, ct, -hw, hw, d, w);
  } else {
    w.begin(RowKind::TermX, i, 0);
    w.begin(RowKind::TermY, i, 0);
  }
  const bool rest = i == d.active_horizon &&
                    ((config_.mpc.terminal_rest && hierarchy_ != Hierarchy::Plain) || d.stopping);
  for (int axis = 0; axis < 2; ++axis) {
    const AxisState& x0 = axis == 0 ? d.x0x : d.x0y;
    int row = w.begin(axis == 0 ? RowKind::RestX : RowKind::RestY, i, 0);
    if (rest) {
      L.A.block(row, axis * N, 1, N) = pred_.G_vel.row(i);
      L.lb(row) = L.ub(row) = -pred_.F_vel.row(i).dot(x0);
    }
    row = w.begin(axis == 0 ? RowKind::RestAccX : RowKind::RestAccY, i, 0);
    if (rest) {
      L.A.block(row, axis * N, 1, N) = pred_.G_acc.row(i);
      L.lb(row) = L.ub(row) = -pred_.F_acc.row(i).dot(x0);
    }
  }
}

// Footstep variables that do not start within the horizon: pinned to 0.
void ProblemBuilder::write_footstep_pins(const PeriodData& d, RowWriter& w) const {
  solver::Level& L = w.L;
  const int used = footsteps_used(d.step_elapsed);
  const int horizon_used = foot_at(d.active_horizon, d.step_elapsed);
  for (int jj = 1; jj <= J_; ++jj) {
    for (int axis = 0; axis < 2; ++axis) {
      const int row = w.begin(axis == 0 ? RowKind::UnusedX : RowKind::UnusedY, 0, jj);
      if (jj > std::min(used, horizon_used)) {
        L.A(row, step_var(jj, axis)) = 1.0;
        L.lb(row) = L.ub(row) = 0.0;
      }
    }
  }
}

// O_i: the static obstacle halfspace normal . c_i >= offset at sample i.
void ProblemBuilder::write_obstacle(int i, const PeriodData& d, RowWriter& w) const {
  const int row = w.begin(RowKind::Obstacle, i, 0);
  if (in_horizon(i, d) && i < static_cast<int>(d.obstacles.size()) && d.obstacles[i].active) {
    const SampleHalfspace& h = d.obstacles[i];
    write_halfspace_row(pred_, d.x0x, d.x0y, i, h.normal, h.offset, kConstraintWeight, w.L, row);
  }
}

// C_i (margin = false) or C'_i (margin = true): one row per person slot,
// (C.7) n . (c_i - m_i) >= D with D of (7.37). With crowd.split_uncertainty
// (Hierarchy 3), C_i holds the real discs and C'_i the whole D(t).
void ProblemBuilder::write_collision(int i, bool margin, const PeriodData& d, RowWriter& w) const {
  const auto& R = config_.robot;
  const double t = i * config_.mpc.tau;
  const bool with_uncertainty =
      margin || !(config_.crowd.split_uncertainty && hierarchy_ == Hierarchy::TimeMitigation);
  for (int k = 0; k < P_; ++k) {
    const int row = w.begin(margin ? RowKind::PersonMargin : RowKind::Person, i, k);
    if (!in_horizon(i, d) || k >= static_cast<int>(d.people.size()) || !d.people[k].active) continue;
    const PredictedPerson& p = d.people[k];
    const Vec2 m = p.position + t * p.velocity;  // (4.9) constant velocity
    const Vec2 n = p.normals[i];
    // (7.37) the predicted radius grows with the uncertainty.
    const double uncertainty = with_uncertainty ? d.position_uncertainty + d.velocity_uncertainty * t : 0.0;
    const double D = R.robot_radius + p.radius + uncertainty + config_.crowd.safety_margin;
    if (out_of_reach(d, m, n, D, t)) continue;  // cannot be active: left free
    write_halfspace_row(pred_, d.x0x, d.x0y, i, n, n.dot(m) + D, kConstraintWeight, w.L, row);
  }
}

// J: the objectives (7.55), sample by sample, then (7.51).
void ProblemBuilder::write_objectives(const PeriodData& d, RowWriter& w) const {
  for (int s = 1; s <= N_; ++s) {
    write_tracking(s, d, w);
    write_comfort(s, d, w);
  }
  write_capture_objective(d, w);
}

// Velocity tracking and CoP centring (within the active horizon) and jerk
// (every sample) of sample s, per axis.
void ProblemBuilder::write_tracking(int s, const PeriodData& d, RowWriter& w) const {
  const auto& W = config_.weights;
  const int N = N_;
  const double wv = std::sqrt(W.velocity), wc = std::sqrt(W.cop_centre), wj = std::sqrt(W.jerk);
  const Vec2 s0 = d.support.position;
  solver::Level& L = w.L;
  const bool active = s <= d.active_horizon;
  const int j = foot_at(s, d.step_elapsed);
  for (int axis = 0; axis < 2; ++axis) {
    const AxisState& x0 = axis == 0 ? d.x0x : d.x0y;
    // velocity tracking: c_dot_i = c_dot_ref
    int row = w.begin(axis == 0 ? RowKind::VelX : RowKind::VelY, s, 0);
    if (active) {
      L.A.block(row, axis * N, 1, N) = wv * pred_.G_vel.row(s);
      L.lb(row) = L.ub(row) = wv * (d.velocity_ref[s](axis) - pred_.F_vel.row(s).dot(x0));
    }
    // CoP centred in the foot: p_i = s_j
    row = w.begin(axis == 0 ? RowKind::CentreX : RowKind::CentreY, s, 0);
    if (active) {
      L.A.block(row, axis * N, 1, N) = wc * pred_.G_cop.row(s);
      double constant = pred_.F_cop.row(s).dot(x0);
      if (j == 0) constant -= s0(axis);
      else L.A(row, step_var(j, axis)) = -wc;
      L.lb(row) = L.ub(row) = -wc * constant;
    }
    // jerk u_{s-1} = 0 (smoothness and regularization), on every sample
    row = w.begin(axis == 0 ? RowKind::JerkX : RowKind::JerkY, s, 0);
    L.A(row, axis * N + (s - 1)) = wj;
    L.lb(row) = L.ub(row) = 0.0;
  }
}

// Comfort distance of sample s: n . (c_s - m_s) >= d_ref per person (soft).
void ProblemBuilder::write_comfort(int s, const PeriodData& d, RowWriter& w) const {
  const auto& W = config_.weights;
  const double wf = std::sqrt(W.comfort);
  const bool active = s <= d.active_horizon;
  const double t = s * config_.mpc.tau;
  for (int k = 0; k < P_; ++k) {
    const int row = w.begin(RowKind::Comfort, s, k);
    if (!active || W.comfort <= 0.0 || k >= static_cast<int>(d.people.size()) || !d.people[k].active) continue;
    const PredictedPerson& p = d.people[k];
    const Vec2 m = p.position + t * p.velocity;
    const Vec2 n = p.normals[s];
    if (out_of_reach(d, m, n, config_.crowd.comfort_distance, t)) continue;
    write_halfspace_row(pred_, d.x0x, d.x0y, s, n, n.dot(m) + config_.crowd.comfort_distance, wf, w.L, row);
  }
}

// (7.51) as an objective: p_N = xi_N at the end of the active horizon.
void ProblemBuilder::write_capture_objective(const PeriodData& d, RowWriter& w) const {
  const int N = N_;
  const double wcp = std::sqrt(config_.weights.capture_point);
  solver::Level& L = w.L;
  const int Na = d.active_horizon;
  for (int axis = 0; axis < 2; ++axis) {
    const AxisState& x0 = axis == 0 ? d.x0x : d.x0y;
    const int row = w.begin(axis == 0 ? RowKind::CpX : RowKind::CpY, Na, 0);
    L.A.block(row, axis * N, 1, N) = wcp * (pred_.G_cop.row(Na) - pred_.G_cp.row(Na));
    L.lb(row) = L.ub(row) = -wcp * (pred_.F_cop.row(Na) - pred_.F_cp.row(Na)).dot(x0);
  }
}

double ProblemBuilder::collision_violation(const PeriodData& d, const Eigen::VectorXd& x, int i,
                                           int* slot) const {
  double worst = 0.0;
  if (slot) *slot = -1;
  const double t = i * config_.mpc.tau;
  const double cx = pred_.F_pos.row(i).dot(d.x0x) + pred_.G_pos.row(i).dot(x.segment(0, N_));
  const double cy = pred_.F_pos.row(i).dot(d.x0y) + pred_.G_pos.row(i).dot(x.segment(N_, N_));
  for (int k = 0; k < static_cast<int>(d.people.size()) && k < P_; ++k) {
    const PredictedPerson& p = d.people[k];
    if (!p.active) continue;
    const Vec2 m = p.position + t * p.velocity;
    const double D = config_.robot.robot_radius + p.radius + d.position_uncertainty + d.velocity_uncertainty * t +
                     config_.crowd.safety_margin;
    const double v = D - p.normals[i].dot(Vec2(cx, cy) - m);
    if (v > worst) {
      worst = v;
      if (slot) *slot = k;
    }
  }
  return worst;
}

double ProblemBuilder::level_violation(const Eigen::VectorXd& x, int level, RowTag* worst_tag) const {
  const solver::Level& L = problem_.levels[level];
  auto ax = ax_.head(L.A.rows());
  ax.noalias() = L.A * x;
  double worst = 0.0;
  for (int r = 0; r < L.A.rows(); ++r) {
    const double a = ax(r);
    const double v = std::max(L.lb(r) - a, a - L.ub(r));
    if (v > worst) {
      worst = v;
      if (worst_tag) *worst_tag = tags_[level][r];
    }
  }
  return worst;
}

double ProblemBuilder::feasibility_violation(const Eigen::VectorXd& x, RowTag* worst_tag) const {
  double worst = 0.0;
  for (std::size_t level = 0; level < problem_.levels.size(); ++level) {
    const solver::Level& L = problem_.levels[level];
    for (int r = 0; r < L.A.rows(); ++r) {
      if (!is_robot_row(tags_[level][r].kind)) continue;
      const double a = L.A.row(r).dot(x);
      const double v = std::max(L.lb(r) - a, a - L.ub(r));
      if (v > worst) {
        worst = v;
        if (worst_tag) *worst_tag = tags_[level][r];
      }
    }
  }
  return worst;
}

const char* to_string(RowKind kind) {
  static const char* const names[kNumRowKinds] = {
      "CoP x (7.11a)", "CoP y (7.11a)", "CoM x (7.11b)", "CoM y (7.11b)", "step placement (7.11c)",
      "capture point x (7.54)", "capture point y (7.54)", "rest velocity x", "rest velocity y",
      "rest acceleration x", "rest acceleration y", "unused footstep x",
      "unused footstep y", "static obstacle", "person", "velocity x", "velocity y", "CoP centre x",
      "CoP centre y", "jerk x", "jerk y", "capture point objective x", "capture point objective y", "comfort", "person (uncertainty margin)"};
  const int k = static_cast<int>(kind);
  return k < kNumRowKinds ? names[k] : "unknown";
}

}  // namespace safewalk::planner
