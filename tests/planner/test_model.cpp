// The CoM model (7.1-7.5) against the closed form, and the problem builder's
// rows against the constraints (7.11a-c), (7.54), (7.37) computed directly.
#include "model.hpp"
#include "problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace safewalk::planner;

TEST(Model, DiscretizationMatchesMatrixExponential) {
  const double tau = 0.1;
  const Discretization d = discretize(tau);
  // Continuous A_hat is nilpotent: exp(A_hat tau) = I + A_hat tau + A_hat^2 tau^2 / 2.
  Eigen::Matrix3d Ah;
  Ah << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  const Eigen::Matrix3d expA = Eigen::Matrix3d::Identity() + Ah * tau + Ah * Ah * tau * tau / 2;
  EXPECT_LT((d.A - expA).norm(), 1e-15);
  // B = int_0^tau exp(A_hat t) dt B_hat, integrated numerically (Simpson).
  Eigen::Vector3d B = Eigen::Vector3d::Zero();
  const int n = 1000;
  for (int k = 0; k <= n; ++k) {
    const double t = tau * k / n;
    const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
    const Eigen::Matrix3d E = Eigen::Matrix3d::Identity() + Ah * t + Ah * Ah * t * t / 2;
    B += w * E.col(2);
  }
  B *= tau / (3.0 * n);
  EXPECT_LT((d.B - B).norm(), 1e-12);
}

TEST(Model, IntegrateEqualsDiscreteStepAndSubsteps) {
  const Discretization d = discretize(0.1);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const AxisState x(u(rng), u(rng), u(rng));
    const double j = 10 * u(rng);
    const AxisState a = integrate(x, j, 0.1);
    const AxisState b = d.A * x + d.B * j;
    EXPECT_LT((a - b).norm(), 1e-14);
    AxisState c = x;
    for (int k = 0; k < 10; ++k) c = integrate(c, j, 0.01);  // semigroup property of the closed form
    EXPECT_LT((a - c).norm(), 1e-12);
  }
}

TEST(Model, PredictionMatchesRecursion) {
  const int N = 18;
  const double omega = std::sqrt(9.81 / 0.8);
  const Prediction P(N, 0.1, omega);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const AxisState x0(u(rng), u(rng), u(rng));
  Eigen::VectorXd U(N);
  for (int i = 0; i < N; ++i) U(i) = 5 * u(rng);
  AxisState x = x0;
  for (int i = 0; i <= N; ++i) {
    EXPECT_NEAR(P.F_pos.row(i).dot(x0) + P.G_pos.row(i).dot(U), x(0), 1e-12);
    EXPECT_NEAR(P.F_vel.row(i).dot(x0) + P.G_vel.row(i).dot(U), x(1), 1e-12);
    EXPECT_NEAR(P.F_acc.row(i).dot(x0) + P.G_acc.row(i).dot(U), x(2), 1e-12);
    EXPECT_NEAR(P.F_cop.row(i).dot(x0) + P.G_cop.row(i).dot(U), x(0) - x(2) / (omega * omega), 1e-12);  // (7.2b)
    EXPECT_NEAR(P.F_cp.row(i).dot(x0) + P.G_cp.row(i).dot(U), x(0) + x(1) / omega, 1e-12);             // (7.50)
    if (i < N) x = integrate(x, U(i), 0.1);
  }
}

namespace {

// Evaluates the row tagged (kind, sample, slot) of level `level` at x.
bool find_row(const ProblemBuilder& b, RowKind kind, int sample, int slot, int* level, int* row) {
  const auto& tags = b.tags();
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (std::size_t r = 0; r < tags[l].size(); ++r)
      if (tags[l][r].kind == kind && tags[l][r].sample == sample && tags[l][r].slot == slot) {
        *level = static_cast<int>(l);
        *row = static_cast<int>(r);
        return true;
      }
  return false;
}

struct Fixture {
  PlannerConfig cfg;
  PeriodData d;
  Fixture() {
    cfg.mpc.reach_speed = 0.0;  // keep every row: this fixture checks them all
    cfg.mpc.jerk_unit = 1.0;    // rows in physical units
    d.x0x = AxisState(0.02, 0.3, 0.1);
    d.x0y = AxisState(-0.01, 0.05, -0.2);
    d.support.position = Vec2(0.05, 0.04);
    d.support.theta = 0.3;
    d.support.side = Side::Left;
    d.step_elapsed = 0.3;
    d.active_horizon = cfg.mpc.horizon_samples;
    d.velocity_ref.assign(cfg.mpc.horizon_samples + 1, Vec2(0.5, 0));
    d.obstacles.assign(cfg.mpc.horizon_samples + 1, SampleHalfspace{});
    PredictedPerson p;
    p.active = true;
    p.id = 4;
    p.position = Vec2(3, 0.2);
    p.velocity = Vec2(-0.5, 0.1);
    p.radius = 0.4;
    p.normals.assign(cfg.mpc.horizon_samples + 1, Vec2(-1, 0.1).normalized());
    d.people = {p};
    d.position_uncertainty = 0.15;
    d.velocity_uncertainty = 0.1;
  }
};

}  // namespace

TEST(ProblemBuilder, RowsEqualTheConstraintsComputedDirectly) {
  Fixture f;
  const int N = f.cfg.mpc.horizon_samples;
  ProblemBuilder b(f.cfg, Hierarchy::TimeMitigation, 1);
  b.build(f.d);
  EXPECT_EQ(b.problem().levels.size(), static_cast<std::size_t>(N + 2));  // F > C_1..C_N > objectives
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd x(b.num_variables());
  for (int k = 0; k < x.size(); ++k) x(k) = u(rng);
  const Prediction& P = b.prediction();
  const double ct = std::cos(0.3), st = std::sin(0.3);
  auto foot = [&](int j) {
    return j == 0 ? f.d.support.position : Vec2(x(b.step_var(j, 0)), x(b.step_var(j, 1)));
  };
  for (int i = 1; i <= N; ++i) {
    const Vec2 c(P.F_pos.row(i).dot(f.d.x0x) + P.G_pos.row(i).dot(x.head(N)),
                 P.F_pos.row(i).dot(f.d.x0y) + P.G_pos.row(i).dot(x.segment(N, N)));
    const Vec2 p(P.F_cop.row(i).dot(f.d.x0x) + P.G_cop.row(i).dot(x.head(N)),
                 P.F_cop.row(i).dot(f.d.x0y) + P.G_cop.row(i).dot(x.segment(N, N)));
    const int j = b.foot_at(i, f.d.step_elapsed);
    const Vec2 s = foot(j);
    // R(theta)^T (p - s): (7.11a)
    const Vec2 pf(ct * (p - s).x() + st * (p - s).y(), -st * (p - s).x() + ct * (p - s).y());
    const Vec2 cf(ct * (c - s).x() + st * (c - s).y(), -st * (c - s).x() + ct * (c - s).y());
    int l, r;
    ASSERT_TRUE(find_row(b, RowKind::CopX, i, 0, &l, &r));
    const auto& L = b.problem().levels[l];
    EXPECT_EQ(l, 0);
    // a x - lb == pf.x + l/2 (row = offset - const; bounds shifted by the same const)
    EXPECT_NEAR(L.A.row(r).dot(x) - L.lb(r), pf.x() + 0.12, 1e-12);
    EXPECT_NEAR(L.ub(r) - L.A.row(r).dot(x), 0.12 - pf.x(), 1e-12);
    ASSERT_TRUE(find_row(b, RowKind::CopY, i, 0, &l, &r));
    EXPECT_NEAR(b.problem().levels[l].A.row(r).dot(x) - b.problem().levels[l].lb(r), pf.y() + 0.07, 1e-12);
    ASSERT_TRUE(find_row(b, RowKind::ComY, i, 0, &l, &r));
    const bool left = (j % 2 == 0);  // support is left; feet alternate
    const auto& LC = b.problem().levels[l];
    if (left) {
      EXPECT_NEAR(LC.ub(r) - LC.A.row(r).dot(x), 0.0 - cf.y(), 1e-12);      // offset <= 0
      EXPECT_NEAR(LC.A.row(r).dot(x) - LC.lb(r), cf.y() + 0.30, 1e-12);     // offset >= -W
    } else {
      EXPECT_NEAR(LC.A.row(r).dot(x) - LC.lb(r), cf.y(), 1e-12);            // offset >= 0
    }
    // collision row (C.7) with (7.37): n.(c - m) >= D(t), in level i
    ASSERT_TRUE(find_row(b, RowKind::Person, i, 0, &l, &r));
    EXPECT_EQ(l, i);
    const auto& LP = b.problem().levels[l];
    const PredictedPerson& q = f.d.people[0];
    const double t = i * 0.1;
    const Vec2 m = q.position + t * q.velocity;
    const double D = 0.5 + 0.4 + 0.15 + 0.1 * t + f.cfg.crowd.safety_margin;
    EXPECT_NEAR(LP.A.row(r).dot(x) - LP.lb(r), q.normals[i].dot(c - m) - D, 1e-12);
    EXPECT_TRUE(std::isinf(LP.ub(r)));
    // step placement (7.11c) where a new foot starts
    if (j >= 1 && b.foot_at(i - 1, f.d.step_elapsed) == j - 1) {
      ASSERT_TRUE(find_row(b, RowKind::Step, i, 0, &l, &r));
      const Vec2 ds = foot(j) - foot(j - 1);
      const double lateral = -st * ds.x() + ct * ds.y();
      const auto& LS = b.problem().levels[l];
      const double gap = 0.14 + 0.01;
      if ((j - 1) % 2 == 0) EXPECT_NEAR(LS.ub(r) - LS.A.row(r).dot(x), -gap - lateral, 1e-12);  // left: dy <= -gap
      else EXPECT_NEAR(LS.A.row(r).dot(x) - LS.lb(r), lateral - gap, 1e-12);                     // right: dy >= gap
    }
  }
  // terminal (7.54): capture point in the last foot
  int l, r;
  ASSERT_TRUE(find_row(b, RowKind::TermX, N, 0, &l, &r));
  const Vec2 xi(P.F_cp.row(N).dot(f.d.x0x) + P.G_cp.row(N).dot(x.head(N)),
                P.F_cp.row(N).dot(f.d.x0y) + P.G_cp.row(N).dot(x.segment(N, N)));
  const Vec2 s = foot(b.foot_at(N, f.d.step_elapsed));
  const double xf = ct * (xi - s).x() + st * (xi - s).y();
  EXPECT_NEAR(b.problem().levels[l].A.row(r).dot(x) - b.problem().levels[l].lb(r), xf + 0.12, 1e-12);
}

// crowd.split_uncertainty (Hierarchy 3): C_i keeps the real discs, and the
// levels C'_1..C'_N after them hold the whole D(t) of (7.37).
TEST(ProblemBuilder, SplitUncertaintyPutsTheMarginInItsOwnLevels) {
  Fixture f;
  f.cfg.crowd.split_uncertainty = true;
  const int N = f.cfg.mpc.horizon_samples;
  ProblemBuilder b(f.cfg, Hierarchy::TimeMitigation, 1);
  b.build(f.d);
  ASSERT_EQ(b.problem().levels.size(), static_cast<std::size_t>(2 * N + 2));  // F > C_1..C_N > C'_1..C'_N > obj
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(b.num_variables(), -0.5, 0.5);
  const Prediction& P = b.prediction();
  const PredictedPerson& q = f.d.people[0];
  for (int i = 1; i <= N; ++i) {
    const Vec2 c(P.F_pos.row(i).dot(f.d.x0x) + P.G_pos.row(i).dot(x.head(N)),
                 P.F_pos.row(i).dot(f.d.x0y) + P.G_pos.row(i).dot(x.segment(N, N)));
    const double t = i * 0.1;
    const Vec2 m = q.position + t * q.velocity;
    const double real = 0.5 + 0.4 + f.cfg.crowd.safety_margin, margin = 0.15 + 0.1 * t;
    int l, r;
    ASSERT_TRUE(find_row(b, RowKind::Person, i, 0, &l, &r));
    EXPECT_EQ(l, i);
    const auto& LC = b.problem().levels[l];
    EXPECT_NEAR(LC.A.row(r).dot(x) - LC.lb(r), q.normals[i].dot(c - m) - real, 1e-12);
    ASSERT_TRUE(find_row(b, RowKind::PersonMargin, i, 0, &l, &r));
    EXPECT_EQ(l, N + i);
    const auto& LM = b.problem().levels[l];
    EXPECT_NEAR(LM.A.row(r).dot(x) - LM.lb(r), q.normals[i].dot(c - m) - real - margin, 1e-12);
  }
  // Other hierarchies ignore it.
  ProblemBuilder h1(f.cfg, Hierarchy::PassiveSafety, 1);
  h1.build(f.d);
  int l, r;
  ASSERT_TRUE(find_row(h1, RowKind::Person, 1, 0, &l, &r));
  EXPECT_FALSE(find_row(h1, RowKind::PersonMargin, 1, 0, &l, &r));
}

TEST(ProblemBuilder, FootScheduleFollowsThePhase) {
  PlannerConfig cfg;
  ProblemBuilder b(cfg, Hierarchy::PassiveSafety, 0);
  // 8 samples per step: from phase 0, samples 1..7 on foot 0, 8..15 on foot 1, 16..18 on foot 2.
  EXPECT_EQ(b.foot_at(7, 0.0), 0);
  EXPECT_EQ(b.foot_at(8, 0.0), 1);
  EXPECT_EQ(b.foot_at(16, 0.0), 2);
  EXPECT_EQ(b.foot_at(1, 0.7), 1);  // last sample of a step: next sample is on the new foot
  EXPECT_EQ(b.footstep_variables(), 3);
  EXPECT_EQ(b.footsteps_used(0.7), 3);
  EXPECT_EQ(b.problem().levels.size(), 2u);
}

TEST(ProblemBuilder, RefillingDoesNotChangeSizes) {
  Fixture f;
  ProblemBuilder b(f.cfg, Hierarchy::Relaxed, 1);
  std::vector<long> sizes;
  for (const auto& L : b.problem().levels) sizes.push_back(L.A.size());
  const double* data0 = b.problem().levels[0].A.data();
  for (double phase : {0.0, 0.1, 0.7}) {
    f.d.step_elapsed = phase;
    b.build(f.d);
  }
  EXPECT_EQ(data0, b.problem().levels[0].A.data());  // same buffer: no reallocation
  for (std::size_t l = 0; l < sizes.size(); ++l) EXPECT_EQ(sizes[l], b.problem().levels[l].A.size());
  EXPECT_TRUE(safewalk::solver::check_problem(b.problem()).empty());
}

// The halfspace row n . c_i >= offset (weight w) against the CoM at sample i
// integrated step by step with the closed form, and its coefficients
// against G_pos written out.
TEST(ProblemBuilder, HalfspaceRowIsTheWeightedHalfspaceOnTheCoM) {
  const int N = 5, i = 3;
  const double tau = 0.1, w = 2.0, offset = 1.3;
  const Prediction P(N, tau, std::sqrt(9.81 / 0.8));
  const AxisState x0x(0.2, 0.4, -0.3), x0y(-0.1, 0.05, 0.6);
  const Vec2 n(0.6, 0.8);
  safewalk::solver::Level L;
  const int extra = 3;  // footstep columns: left untouched
  L.A = Eigen::MatrixXd::Zero(2, 2 * N + extra);
  L.lb = Eigen::VectorXd::Constant(2, -safewalk::solver::kInfinity);
  L.ub = Eigen::VectorXd::Constant(2, safewalk::solver::kInfinity);
  write_halfspace_row(P, x0x, x0y, i, n, offset, w, L, 1);
  // Row 0 untouched.
  EXPECT_EQ(L.A.row(0).norm(), 0.0);
  EXPECT_TRUE(std::isinf(L.lb(0)) && L.lb(0) < 0);
  EXPECT_TRUE(std::isinf(L.ub(1)) && L.ub(1) > 0);
  EXPECT_EQ(L.A.row(1).tail(extra).norm(), 0.0);
  // Coefficient of jerk u_k on c_i: tau^3/6 + (i-k-1) tau^3/2 + (i-k-1)^2 tau^3/2
  // (the jerk's own interval, then the velocity and acceleration it leaves).
  for (int k = 0; k < N; ++k) {
    const int m = i - k - 1;
    const double g = k < i ? std::pow(tau, 3) * (1.0 / 6.0 + 0.5 * m + 0.5 * m * m) : 0.0;
    EXPECT_NEAR(L.A(1, k), w * n.x() * g, 1e-15) << k;
    EXPECT_NEAR(L.A(1, N + k), w * n.y() * g, 1e-15) << k;
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd U(2 * N + extra);
    for (int k = 0; k < U.size(); ++k) U(k) = u(rng);
    AxisState x = x0x, y = x0y;
    for (int k = 0; k < i; ++k) {
      x = integrate(x, U(k), tau);
      y = integrate(y, U(N + k), tau);
    }
    const double lhs = n.x() * x(0) + n.y() * y(0);
    // A U >= lb  <=>  w (n . c_i - offset) >= 0
    EXPECT_NEAR(L.A.row(1).dot(U) - L.lb(1), w * (lhs - offset), 1e-12);
  }
}

// The obstacle row O_i is that halfspace with weight 1, in level 0.
TEST(ProblemBuilder, ObstacleRowIsItsHalfspace) {
  Fixture f;
  const int i = 4;
  f.d.obstacles[i].active = true;
  f.d.obstacles[i].normal = Vec2(-0.8, 0.6);
  f.d.obstacles[i].offset = -2.5;
  ProblemBuilder b(f.cfg, Hierarchy::TimeMitigation, 1);
  b.build(f.d);
  int l, r;
  ASSERT_TRUE(find_row(b, RowKind::Obstacle, i, 0, &l, &r));
  EXPECT_EQ(l, 0);
  const auto& L = b.problem().levels[l];
  safewalk::solver::Level expected;
  expected.A = Eigen::MatrixXd::Zero(1, b.num_variables());
  expected.lb = Eigen::VectorXd::Constant(1, -safewalk::solver::kInfinity);
  expected.ub = Eigen::VectorXd::Constant(1, safewalk::solver::kInfinity);
  write_halfspace_row(b.prediction(), f.d.x0x, f.d.x0y, i, f.d.obstacles[i].normal, -2.5, 1.0, expected, 0);
  EXPECT_EQ(L.A.row(r), expected.A.row(0));
  EXPECT_EQ(L.lb(r), expected.lb(0));
  EXPECT_TRUE(std::isinf(L.ub(r)));
  // Inactive samples leave the row free.
  ASSERT_TRUE(find_row(b, RowKind::Obstacle, i + 1, 0, &l, &r));
  EXPECT_EQ(b.problem().levels[l].A.row(r).norm(), 0.0);
  EXPECT_TRUE(std::isinf(b.problem().levels[l].lb(r)));
}
