// The plant against independent oracles: the discrete model (7.4)-(7.5) built
// from its matrices, and the matrix exponential of the continuous system (7.2a).
#include "safewalk/sim/plant.hpp"

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>
#include <gtest/gtest.h>

#include <random>

using namespace safewalk::sim;

namespace {

// x = (c, c_dot, c_ddot) of one axis, as in (7.1).
Eigen::Vector3d axis(const ComState& s, int i) {
  return {s.position[i], s.velocity[i], s.acceleration[i]};
}

ComState random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  ComState s;
  s.position = Vec2(u(rng), u(rng));
  s.velocity = Vec2(u(rng), u(rng));
  s.acceleration = Vec2(u(rng), u(rng));
  return s;
}

}  // namespace

TEST(Plant, MatchesTheDiscreteModelMatrices) {  // (7.4a), (7.5)
  const double tau = 0.1;
  Eigen::Matrix3d A;
  A << 1, tau, tau * tau / 2, 0, 1, tau, 0, 0, 1;
  const Eigen::Vector3d B(tau * tau * tau / 6, tau * tau / 2, tau);
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const ComState x = random_state(rng);
    const Vec2 jerk(std::uniform_real_distribution<double>(-50, 50)(rng),
                    std::uniform_real_distribution<double>(-50, 50)(rng));
    const ComState next = integrate_jerk(x, jerk, tau);
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d expected = A * axis(x, i) + B * jerk[i];
      EXPECT_LT((axis(next, i) - expected).cwiseAbs().maxCoeff(), 1e-12) << "axis " << i;
    }
  }
}

TEST(Plant, MatchesTheExponentialOfTheContinuousSystem) {  // (7.2a) with constant jerk
  // Augmented state z = (c, c_dot, c_ddot, j): z_dot = M z, z(dt) = exp(M dt) z(0).
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 1) = 1;
  M(1, 2) = 1;
  M(2, 3) = 1;
  std::mt19937_64 rng(5);
  for (double dt : {0.01, 0.1, 0.37, 1.0}) {
    const Eigen::Matrix4d E = (M * dt).exp();
    for (int trial = 0; trial < 20; ++trial) {
      const ComState x = random_state(rng);
      const Vec2 jerk(std::uniform_real_distribution<double>(-20, 20)(rng), 3.0);
      const ComState next = integrate_jerk(x, jerk, dt);
      for (int i = 0; i < 2; ++i) {
        Eigen::Vector4d z;
        z << axis(x, i), jerk[i];
        const Eigen::Vector4d expected = E * z;
        EXPECT_LT((axis(next, i) - expected.head<3>()).cwiseAbs().maxCoeff(), 1e-11)
            << "dt " << dt << " axis " << i;
      }
    }
  }
}

TEST(Plant, CopAndCapturePoint) {  // (7.2b): p = c - c_ddot / omega^2
  ComState x;
  x.position = Vec2(1.0, -2.0);
  x.velocity = Vec2(0.5, 0.0);
  x.acceleration = Vec2(3.5, -7.0);
  const double omega = 3.5;
  EXPECT_NEAR(centre_of_pressure(x, omega).x(), 1.0 - 3.5 / 12.25, 1e-15);
  EXPECT_NEAR(centre_of_pressure(x, omega).y(), -2.0 + 7.0 / 12.25, 1e-15);
  EXPECT_NEAR(capture_point(x, omega).x(), 1.0 + 0.5 / 3.5, 1e-15);
}

TEST(Plant, SwitchesTheSupportFootWhenTheStepEnds) {
  Footstep left{Vec2(0.0, 0.05), 0.0, Side::Left, 0.0, 0.8};
  Footstep right{Vec2(0.2, -0.12), 0.0, Side::Right, 0.8, 0.8};
  RobotPlant plant(ComState{}, left, 0.0, 0.0);
  for (int k = 1; k < 8; ++k) {
    EXPECT_EQ(plant.advance(Vec2::Zero(), 0.1, &right), FootEvent::Kept) << "period " << k;
    EXPECT_NEAR(plant.step_elapsed(), 0.1 * k, 1e-12);
  }
  // Eight additions of 0.1 s end the 0.8 s step although they sum to 0.7999999999999999.
  EXPECT_EQ(plant.advance(Vec2::Zero(), 0.1, &right), FootEvent::Switched);
  EXPECT_EQ(plant.support().side, Side::Right);
  EXPECT_EQ(plant.previous_support().side, Side::Left);
  EXPECT_DOUBLE_EQ(plant.step_elapsed(), 0.0);
  EXPECT_NEAR(plant.support().start_time, 0.8, 1e-12);
  EXPECT_NEAR(plant.time(), 0.8, 1e-12);
}

TEST(Plant, StaysOnItsFootWithoutANextFootstep) {
  Footstep left{Vec2(0.0, 0.05), 0.0, Side::Left, 0.0, 0.3};
  RobotPlant plant(ComState{}, left, 0.25, 1.0);
  EXPECT_NEAR(plant.support().start_time, 0.75, 1e-12);
  EXPECT_EQ(plant.advance(Vec2::Zero(), 0.1, nullptr), FootEvent::Overrun);
  EXPECT_EQ(plant.support().side, Side::Left);
  EXPECT_NEAR(plant.step_elapsed(), 0.35, 1e-12);
  // Held for one more period: the state leaves the planner its minimum time.
  EXPECT_NEAR(plant.support().duration - plant.step_elapsed(), 0.1, 1e-12);
}
