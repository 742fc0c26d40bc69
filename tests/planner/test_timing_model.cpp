// The CoM prediction polynomial in tau (timing_model.hpp, thesis (7.19)-(7.20))
// against an independent integration of the constant-jerk model, against the
// fixed-tau jerk model of model.hpp at tau = 0.1 s, and the Bernstein control
// points (Appendix A) against the range of the quadratics on fine grids.
#include "constant_jerk.hpp"
#include "model.hpp"
#include "safe_rows.hpp"
#include "timing_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace safewalk::planner;

namespace {

constexpr int kN = 18;
const double kOmega = std::sqrt(9.81 / 0.8);

using States = test::AxisStates;
using test::integrate_constant_jerk;

}  // namespace

TEST(TimingModel, MatchesConstantJerkIntegrationForEveryTau) {
  const TimingPrediction T(kN, kOmega);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Vector3d x0(u(rng), u(rng), 2 * u(rng));
    Eigen::VectorXd a(kN);
    for (int i = 0; i < kN; ++i) a(i) = 3 * u(rng);
    for (const double tau : {0.03, 0.05, 0.08, 0.1, 0.13, 0.2, 0.35}) {
      const States s = integrate_constant_jerk(x0, a, tau);
      for (int i = 0; i <= kN; ++i) {
        const double scale = 1.0 + std::abs(s.c[i]) + std::abs(s.v[i]) + std::abs(s.a[i]);
        EXPECT_NEAR(T.pos.value(i, x0, a, tau), s.c[i], 1e-13 * scale) << "i " << i << " tau " << tau;
        EXPECT_NEAR(T.vel.value(i, x0, a, tau), s.v[i], 1e-13 * scale);
        EXPECT_NEAR(T.acc.value(i, x0, a, tau), s.a[i], 1e-13 * scale);
        EXPECT_NEAR(T.cop.value(i, x0, a, tau), s.c[i] - s.a[i] / (kOmega * kOmega), 1e-13 * scale);
        EXPECT_NEAR(T.cp.value(i, x0, a, tau), s.c[i] + s.v[i] / kOmega, 1e-13 * scale);
      }
    }
  }
}

TEST(TimingModel, EqualsTheJerkModelAtTheConfiguredPeriod) {
  const double tau = 0.1;
  const Prediction P(kN, tau, kOmega);
  const TimingPrediction T(kN, kOmega);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const AxisState x0(u(rng), u(rng), u(rng));
    Eigen::VectorXd jerks(kN);
    for (int i = 0; i < kN; ++i) jerks(i) = 20 * u(rng);
    // The accelerations of that plan: a_i = a_0 + tau (u_0 + ... + u_{i-1}).
    Eigen::VectorXd a(kN);
    double acc = x0(2);
    for (int i = 0; i < kN; ++i) a(i) = acc += tau * jerks(i);
    const Eigen::VectorXd pos = P.F_pos * x0 + P.G_pos * jerks, vel = P.F_vel * x0 + P.G_vel * jerks,
                          accs = P.F_acc * x0 + P.G_acc * jerks, cop = P.F_cop * x0 + P.G_cop * jerks,
                          cp = P.F_cp * x0 + P.G_cp * jerks;
    for (int i = 0; i <= kN; ++i) {
      EXPECT_NEAR(T.pos.value(i, x0, a, tau), pos(i), 1e-12);
      EXPECT_NEAR(T.vel.value(i, x0, a, tau), vel(i), 1e-12);
      EXPECT_NEAR(T.acc.value(i, x0, a, tau), accs(i), 1e-12);
      EXPECT_NEAR(T.cop.value(i, x0, a, tau), cop(i), 1e-12);
      EXPECT_NEAR(T.cp.value(i, x0, a, tau), cp(i), 1e-12);
    }
  }
}

TEST(Bernstein, ControlPointsBoundTheQuadraticOnTheInterval) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  constexpr int kGrid = 2001;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d q(u(rng), 10 * u(rng), 100 * u(rng));
    const double lo = 0.05 + 0.1 * (u(rng) + 1), hi = lo + 0.1 * (u(rng) + 1);
    const Eigen::Vector3d b = bernstein_matrix({lo, hi}) * q;
    const auto at = [&](double t) { return q(0) + q(1) * t + q(2) * t * t; };
    EXPECT_NEAR(b(0), at(lo), 1e-12);  // the end points are control points
    EXPECT_NEAR(b(2), at(hi), 1e-12);
    // b1: the tangents at both ends meet at tau = (lo + hi) / 2, at height b1.
    const double mid = 0.5 * (lo + hi);
    EXPECT_NEAR(b(1), at(lo) + (q(1) + 2 * q(2) * lo) * (mid - lo), 1e-12);
    EXPECT_NEAR(b(1), at(hi) + (q(1) + 2 * q(2) * hi) * (mid - hi), 1e-12);
    double qmin = INFINITY, qmax = -INFINITY;
    for (int k = 0; k < kGrid; ++k) {
      const double v = at(lo + (hi - lo) * k / (kGrid - 1));
      qmin = std::min(qmin, v);
      qmax = std::max(qmax, v);
    }
    EXPECT_GE(qmin, b.minCoeff() - 1e-12);
    EXPECT_LE(qmax, b.maxCoeff() + 1e-12);
  }
}

TEST(Bernstein, CollapsesToTheValueOnAPoint) {
  const Eigen::Vector3d q(0.3, -2.0, 7.0);
  const double tau = 0.1;
  const Eigen::Vector3d b = bernstein_matrix({tau, tau}) * q;
  const double value = q(0) + q(1) * tau + q(2) * tau * tau;
  for (int p = 0; p < 3; ++p) EXPECT_NEAR(b(p), value, 1e-15);
}

TEST(Bernstein, ControlPointsOfTheStatesAreLinearInTheAccelerations) {
  const TimingPrediction T(kN, kOmega);
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1, 1);
  const Interval box{0.08, 0.12};
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d x0(u(rng), u(rng), u(rng));
    Eigen::VectorXd a(kN);
    for (int i = 0; i < kN; ++i) a(i) = 3 * u(rng);
    for (const TauPolynomials* q : {&T.pos, &T.vel, &T.cop, &T.cp}) {
      for (int i = 0; i <= kN; ++i) {
        const ControlPoints cp = control_points(*q, i, box);
        const Eigen::Vector3d b = cp.F * x0 + cp.G * a;
        // Each state of the exact integration, for tau in the box, is in [min b, max b].
        for (int k = 0; k <= 40; ++k) {
          const double tau = box.lo + box.width() * k / 40;
          const States s = integrate_constant_jerk(x0, a, tau);
          double v = 0.0;
          if (q == &T.pos) v = s.c[i];
          else if (q == &T.vel) v = s.v[i];
          else if (q == &T.cop) v = s.c[i] - s.a[i] / (kOmega * kOmega);
          else v = s.c[i] + s.v[i] / kOmega;
          EXPECT_GE(v, b.minCoeff() - 1e-12);
          EXPECT_LE(v, b.maxCoeff() + 1e-12);
        }
      }
    }
  }
}
