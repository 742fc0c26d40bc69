// safewalk::planner — the CoM prediction as polynomials of the sampling
// period tau, in acceleration variables (thesis (7.19)-(7.20)).
//
// Per axis the variables are the CoM accelerations a_1 .. a_N at the samples
// of the horizon (a_0, the measured one, is part of the initial state x_0 =
// (c_0, c_dot_0, a_0)). Between two samples the acceleration is linear (the
// jerk (a_i - a_{i-1}) / tau is constant, (7.19)), so that, composing (7.20)
// over the horizon,
//     c_dot_i(tau) = c_dot_0 + tau V_i,
//         V_i = a_0/2 + a_1 + ... + a_{i-1} + a_i/2           (V_0 = 0)
//     c_i(tau)     = c_0 + i tau c_dot_0 + tau^2 P_i,
//         P_i = sum_{k=1..i} [V_{k-1} + (2 a_{k-1} + a_k)/6]   (P_0 = 0)
//     c_ddot_i     = a_i
//     p_i  = c_i - a_i / omega^2      (CoP, (7.2b))
//     xi_i = c_i + c_dot_i / omega    (capture point, (7.50))
// Every output is a quadratic in tau, q_i(tau) = q0_i + q1_i tau + q2_i tau^2,
// whose coefficients are affine in the variables:
//     qk_i = F[k].row(i) x_0 + G[k].row(i) a,   k = 0, 1, 2.
// At a fixed tau this is the same model as model.hpp (a change of variables:
// jerks u_i = (a_{i+1} - a_i) / tau).
#pragma once

#include "model.hpp"

#include <array>

namespace safewalk::planner {

/// Number of coefficients of a quadratic in tau (1, tau, tau^2).
constexpr int kTauCoefficients = 3;

/// One output over the horizon: coefficient k of sample i (rows i = 0..N) is
/// F[k].row(i) . x_0 + G[k].row(i) . a. F[k] is (N+1) x 3, G[k] (N+1) x N.
struct TauPolynomials {
  std::array<Eigen::MatrixXd, kTauCoefficients> F;
  std::array<Eigen::MatrixXd, kTauCoefficients> G;

  /// (q0, q1, q2) of sample i for the initial state x0 and accelerations a (size N).
  Eigen::Vector3d coefficients(int i, const AxisState& x0, const Eigen::Ref<const Eigen::VectorXd>& a) const;
  /// q_i(tau).
  double value(int i, const AxisState& x0, const Eigen::Ref<const Eigen::VectorXd>& a, double tau) const;
};

/// The outputs of one axis as polynomials of tau, for a horizon of N samples
/// (the two axes share them).
struct TimingPrediction {
  int N = 0;
  double omega = 0.0;
  TauPolynomials pos, vel, acc, cop, cp;

  TimingPrediction() = default;
  TimingPrediction(int N, double omega);
};

}  // namespace safewalk::planner
