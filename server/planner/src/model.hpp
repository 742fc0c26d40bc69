// safewalk::planner — the jerk-controlled CoM model (thesis 7.1-7.5).
//
// Per axis, the state is (c, c_dot, c_ddot) and the input the CoM jerk,
// constant over each sampling period tau:
//     x_{i+1} = A x_i + B u_i                                   (7.4a)
//     A = [[1, tau, tau^2/2], [0, 1, tau], [0, 0, 1]],
//     B = [tau^3/6, tau^2/2, tau]                               (7.5)
//     CoP  p  = c - c_ddot / omega^2                            (7.2b, 7.3)
//     capture point xi = c + c_dot / omega                      (7.50)
// The two axes share the same matrices. Predictions over N samples are
// linear in the stacked jerks U = (u_0 .. u_{N-1}):
//     q_i = F_q[i] x_0 + G_q[i] U       for q in {c, c_dot, c_ddot, p, xi}
#pragma once

#include <Eigen/Core>

namespace safewalk::planner {

using AxisState = Eigen::Vector3d;  ///< (c, c_dot, c_ddot) of one axis

/// Exact discretization of the triple integrator (7.5).
struct Discretization {
  Eigen::Matrix3d A;
  Eigen::Vector3d B;
};
Discretization discretize(double tau);

/// Closed-form state after applying jerk `jerk` for `dt` seconds.
AxisState integrate(const AxisState& x, double jerk, double dt);

/// Prediction matrices for a horizon of N samples (rows i = 0..N).
struct Prediction {
  int N = 0;
  double tau = 0.0;
  double omega = 0.0;
  // (N+1) x 3 free responses and (N+1) x N forced responses of each output.
  Eigen::MatrixXd F_pos, F_vel, F_acc, F_cop, F_cp;
  Eigen::MatrixXd G_pos, G_vel, G_acc, G_cop, G_cp;

  Prediction() = default;
  Prediction(int N, double tau, double omega);
  /// The same matrices for another tau (same N and omega), in place: no
  /// allocation once the scratch below is sized (the Safe SQP period's
  /// fixed-timing problem of tau*).
  void set_tau(double tau);

  // Scratch of set_tau: the stacked A^i and forced responses, one product.
  Eigen::MatrixXd stacked_F, stacked_G, step_product;
};

}  // namespace safewalk::planner
