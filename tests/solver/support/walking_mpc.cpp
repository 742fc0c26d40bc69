#include "walking_mpc.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::solver::testing {

namespace {
constexpr double kFootLength = 0.24, kFootWidth = 0.14;  // CoP box (table 8.1)
constexpr double kStride = 0.30, kGap = 0.01;            // (7.11b-c)
constexpr double kCollisionDistance = 1.0;               // D_robot + D_person
constexpr double kFieldOfView = 4.0;
constexpr double kVelocityRef = 0.5;
constexpr double kJerkWeight = 0.03, kStepWeight = 0.1;
constexpr double kMaxVelocity = 1.0, kMaxAcceleration = 3.0;
constexpr int kRowsPerSample = 8;   // cop x/y, region x/y, velocity x/y, acceleration x/y
constexpr int kObjPerSample = 4;    // velocity x/y, jerk x/y
}  // namespace

WalkingMpc::WalkingMpc(const WalkingMpcOptions& options) : opt_(options), rng_(options.seed) {
  const double t = tau_;
  A_ << 1, t, t * t / 2, 0, 1, t, 0, 0, 1;
  B_ << t * t * t / 6, t * t / 2, t;
  s_[0] = Eigen::Vector3d(0.0, 0.0, 0.0);
  s_[1] = Eigen::Vector3d(0.05, 0.0, 0.0);
  support_ = Eigen::Vector2d(0.0, 0.08);
  remaining_ = opt_.samples_per_step;
  people_.resize(opt_.people);
  for (Person& p : people_) {
    respawn(p);
    p.p.x() -= std::uniform_real_distribution<double>(0.0, 3.0)(rng_);
  }
}

void WalkingMpc::respawn(Person& person) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  person.p = Eigen::Vector2d(s_[0][0] + 4.0 + 3.0 * u(rng_), s_[1][0] + 3.0 * (u(rng_) - 0.5));
  person.v = Eigen::Vector2d(-0.3 - 0.5 * u(rng_), 0.2 * (u(rng_) - 0.5));
}

void WalkingMpc::build(Problem& pb) const {
  const int N = opt_.samples, F = opt_.footsteps, n = num_variables();
  const int S = opt_.person_slots;
  const bool hot = opt_.hierarchy_of_time;
  const int P = hot ? N + 2 : 2;
  pb.num_variables = n;
  pb.levels.resize(P);
  const int feas_rows = N * kRowsPerSample + 2 * F + 2 + (hot ? 0 : N * S);
  auto size_level = [&](Level& L, int m) {
    L.A.setZero(m, n);
    L.lb.setConstant(m, -kInfinity);
    L.ub.setConstant(m, kInfinity);
    L.x_lb.resize(0);
    L.x_ub.resize(0);
  };
  size_level(pb.levels[0], feas_rows);
  if (hot)
    for (int i = 0; i < N; ++i) size_level(pb.levels[1 + i], S);
  Level& obj = pb.levels[P - 1];
  size_level(obj, N * kObjPerSample + 2 * F);

  // Prediction: s_i = A^i s_0 + sum_{l<i} A^{i-1-l} B u_l, per axis.
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> Su(N + 1, Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, N));
  for (int i = 1; i <= N; ++i) {
    Su[i] = A_ * Su[i - 1];
    Su[i].col(i - 1) = B_;
  }
  auto foot_of = [&](int i) {  // 0 = current support, 1..F = variables
    if (i <= remaining_) return 0;
    return std::min(F, 1 + (i - remaining_ - 1) / opt_.samples_per_step);
  };
  auto foot_var = [&](int j, int axis) { return 2 * N + 2 * (j - 1) + axis; };
  const Eigen::RowVector3d w_pos(1, 0, 0), w_vel(0, 1, 0), w_acc(0, 0, 1), w_cop(1, 0, -1.0 / omega2_),
      w_cp(1, 1.0 / std::sqrt(omega2_), 0);

  // Writes  w . s_i(axis) - c_f * foot(axis)  in [lo, hi] into row r of L.
  auto write = [&](Level& L, int r, int i, int axis, const Eigen::RowVector3d& w, double scale, double c_foot,
                   double lo, double hi) {
    Eigen::Matrix3d Ap = Eigen::Matrix3d::Identity();
    for (int k = 0; k < i; ++k) Ap = A_ * Ap;
    const double c0 = scale * w.dot(Ap * s_[axis]);
    L.A.row(r).segment(axis * N, N) += scale * w * Su[i];
    double foot_const = 0.0;
    if (c_foot != 0.0) {
      const int j = foot_of(i);
      if (j == 0) foot_const = c_foot * support_[axis];
      else L.A(r, foot_var(j, axis)) -= c_foot;
    }
    L.lb[r] = std::isfinite(lo) ? lo - c0 + foot_const : -kInfinity;
    L.ub[r] = std::isfinite(hi) ? hi - c0 + foot_const : kInfinity;
  };

  Level& feas = pb.levels[0];
  const double half[2] = {kFootLength / 2, kFootWidth / 2};
  for (int i = 1; i <= N; ++i) {
    const int r0 = (i - 1) * kRowsPerSample;
    for (int a = 0; a < 2; ++a) {
      write(feas, r0 + a, i, a, w_cop, 1.0, 1.0, -half[a], half[a]);                       // CoP in the foot box
      write(feas, r0 + 2 + a, i, a, w_pos, 1.0, 1.0, -kStride / 2 - 0.05, kStride / 2 + 0.05);  // CoM region
      write(feas, r0 + 4 + a, i, a, w_vel, 1.0, 0.0, -kMaxVelocity, kMaxVelocity);
      write(feas, r0 + 6 + a, i, a, w_acc, 1.0, 0.0, -kMaxAcceleration, kMaxAcceleration);
    }
  }
  // Step kinematics: F_j - F_{j-1}.
  int r = N * kRowsPerSample;
  for (int j = 1; j <= F; ++j, r += 2) {
    const int side_j = (j % 2 == 1) ? -side_ : side_;  // side of foot j
    for (int a = 0; a < 2; ++a) {
      feas.A(r + a, foot_var(j, a)) = 1.0;
      double prev_const = 0.0;
      if (j == 1) prev_const = support_[a];
      else feas.A(r + a, foot_var(j - 1, a)) = -1.0;
      double lo = -kStride, hi = kStride;
      if (a == 1) {
        const double inner = kFootWidth + kGap;
        lo = side_j > 0 ? inner : -inner - kStride;
        hi = side_j > 0 ? inner + kStride : -inner;
      }
      feas.lb[r + a] = lo + prev_const;
      feas.ub[r + a] = hi + prev_const;
    }
  }
  // Terminal capture point inside the last foot.
  for (int a = 0; a < 2; ++a) write(feas, r + a, N, a, w_cp, 1.0, 1.0, -half[a], half[a]);
  r += 2;
  // Collision avoidance: n . c_i <= n . m_i - D (linearized around the CoM moving at its current velocity).
  for (int i = 1; i <= N; ++i) {
    Level& L = hot ? pb.levels[i] : feas;
    const int base = hot ? 0 : r + (i - 1) * S;
    const Eigen::Vector2d c_nom(s_[0][0] + i * tau_ * s_[0][1], s_[1][0] + i * tau_ * s_[1][1]);
    for (int k = 0; k < std::min(S, static_cast<int>(people_.size())); ++k) {
      const Eigen::Vector2d m = people_[k].p + i * tau_ * people_[k].v;
      const Eigen::Vector2d d = m - c_nom;
      if (d.norm() > kFieldOfView || d.norm() < 1e-6) continue;  // free row
      const Eigen::Vector2d nrm = d.normalized();
      const int row = base + k;
      double c0 = 0.0;
      for (int a = 0; a < 2; ++a) {
        Eigen::Matrix3d Ap = Eigen::Matrix3d::Identity();
        for (int q = 0; q < i; ++q) Ap = A_ * Ap;
        L.A.row(row).segment(a * N, N) += nrm[a] * w_pos * Su[i];
        c0 += nrm[a] * w_pos.dot(Ap * s_[a]);
      }
      L.lb[row] = -kInfinity;
      L.ub[row] = nrm.dot(m) - kCollisionDistance - c0;
    }
  }
  // Objectives: velocity tracking, small jerk, footsteps near nominal.
  for (int i = 1; i <= N; ++i) {
    const int r0 = (i - 1) * kObjPerSample;
    write(obj, r0 + 0, i, 0, w_vel, 1.0, 0.0, kVelocityRef, kVelocityRef);
    write(obj, r0 + 1, i, 1, w_vel, 1.0, 0.0, 0.0, 0.0);
    for (int a = 0; a < 2; ++a) {
      obj.A(r0 + 2 + a, a * N + i - 1) = kJerkWeight;
      obj.lb[r0 + 2 + a] = obj.ub[r0 + 2 + a] = 0.0;
    }
  }
  r = N * kObjPerSample;
  for (int j = 1; j <= F; ++j, r += 2) {
    const int side_j = (j % 2 == 1) ? -side_ : side_;
    const double t_land = (remaining_ + (j - 1) * opt_.samples_per_step) * tau_;
    const Eigen::Vector2d nominal(s_[0][0] + kVelocityRef * t_land + 0.1, s_[1][0] + side_j * 0.1);
    for (int a = 0; a < 2; ++a) {
      obj.A(r + a, foot_var(j, a)) = kStepWeight;
      obj.lb[r + a] = obj.ub[r + a] = kStepWeight * nominal[a];
    }
  }
}

void WalkingMpc::shift(const Eigen::VectorXd& x, const ActiveSet& as, Eigen::VectorXd& x_next,
                       ActiveSet& as_next) const {
  const int N = opt_.samples, F = opt_.footsteps, S = opt_.person_slots;
  const bool step = remaining_ == 1;
  x_next = x;
  for (int a = 0; a < 2; ++a)
    for (int l = 0; l + 1 < N; ++l) x_next[a * N + l] = x[a * N + l + 1];
  if (step) {
    for (int j = 1; j < F; ++j)
      for (int a = 0; a < 2; ++a) x_next[2 * N + 2 * (j - 1) + a] = x[2 * N + 2 * j + a];
  }
  as_next = as;
  auto shift_blocks = [&](std::vector<Bound>& rows, int first, int block, int count) {
    for (int i = 0; i + 1 < count; ++i)
      for (int b = 0; b < block; ++b) rows[first + i * block + b] = rows[first + (i + 1) * block + b];
  };
  std::vector<Bound>& feas = as_next.rows[0];
  shift_blocks(feas, 0, kRowsPerSample, N);
  if (step) shift_blocks(feas, N * kRowsPerSample, 2, F);
  if (opt_.hierarchy_of_time) {
    for (int i = 1; i < N; ++i) as_next.rows[i] = as.rows[i + 1];
  } else {
    shift_blocks(feas, N * kRowsPerSample + 2 * F + 2, S, N);
  }
  std::vector<Bound>& obj = as_next.rows.back();
  shift_blocks(obj, 0, kObjPerSample, N);
}

void WalkingMpc::advance(const Eigen::VectorXd& x) {
  const int N = opt_.samples;
  for (int a = 0; a < 2; ++a) s_[a] = A_ * s_[a] + B_ * x[a * N];
  if (--remaining_ == 0) {
    support_ = Eigen::Vector2d(x[2 * N], x[2 * N + 1]);
    side_ = -side_;
    remaining_ = opt_.samples_per_step;
  }
  for (Person& p : people_) {
    p.p += tau_ * p.v;
    if (p.p.x() < s_[0][0] - 2.0) respawn(p);
  }
}

std::vector<ClosedLoopPeriod> closed_loop(const WalkingMpcOptions& options, const Settings& settings, int periods,
                                          int skip) {
  WalkingMpc mpc(options);
  LexLsSolver solver(settings);
  std::vector<ClosedLoopPeriod> out;
  Eigen::VectorXd xg;
  ActiveSet ag;
  for (int k = 0; k < periods; ++k) {
    ClosedLoopPeriod p;
    mpc.build(p.problem);
    WarmStart ws;
    if (k > 0) ws = {&ag, &xg};
    const Result& r = solver.solve(p.problem, ws);
    p.x_guess = xg;
    p.as_guess = ag;
    p.x_final = r.x;
    p.as_final = r.active_set;
    if (k >= skip) out.push_back(p);
    mpc.shift(r.x, r.active_set, xg, ag);
    mpc.advance(r.x);
  }
  return out;
}

}  // namespace safewalk::solver::testing
