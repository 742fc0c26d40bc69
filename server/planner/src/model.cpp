#include "model.hpp"

namespace safewalk::planner {

Discretization discretize(double tau) {
  Discretization d;
  d.A << 1.0, tau, 0.5 * tau * tau,  //
      0.0, 1.0, tau,                 //
      0.0, 0.0, 1.0;
  d.B << tau * tau * tau / 6.0, 0.5 * tau * tau, tau;
  return d;
}

AxisState integrate(const AxisState& x, double jerk, double dt) {
  const double dt2 = dt * dt;
  return {x(0) + x(1) * dt + 0.5 * x(2) * dt2 + jerk * dt2 * dt / 6.0,
          x(1) + x(2) * dt + 0.5 * jerk * dt2, x(2) + jerk * dt};
}

Prediction::Prediction(int N_, double tau_, double omega_) : N(N_), tau(tau_), omega(omega_) {
  const Discretization d = discretize(tau);
  Eigen::MatrixXd F(3 * (N + 1), 3);  // stacked A^i
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3 * (N + 1), N);
  F.block<3, 3>(0, 0).setIdentity();
  for (int i = 1; i <= N; ++i) {
    F.block<3, 3>(3 * i, 0) = d.A * F.block<3, 3>(3 * (i - 1), 0);
    // x_i = A x_{i-1} + B u_{i-1}
    G.block(3 * i, 0, 3, N) = d.A * G.block(3 * (i - 1), 0, 3, N);
    G.block<3, 1>(3 * i, i - 1) += d.B;
  }
  auto pick = [&](const Eigen::MatrixXd& M, int component) {
    Eigen::MatrixXd out(N + 1, M.cols());
    for (int i = 0; i <= N; ++i) out.row(i) = M.row(3 * i + component);
    return out;
  };
  F_pos = pick(F, 0);
  F_vel = pick(F, 1);
  F_acc = pick(F, 2);
  G_pos = pick(G, 0);
  G_vel = pick(G, 1);
  G_acc = pick(G, 2);
  const double w2 = omega * omega;
  F_cop = F_pos - F_acc / w2;  // (7.2b)
  G_cop = G_pos - G_acc / w2;
  F_cp = F_pos + F_vel / omega;  // (7.50)
  G_cp = G_pos + G_vel / omega;
}

void Prediction::set_tau(double tau_) {
  tau = tau_;
  const Discretization d = discretize(tau);
  Eigen::MatrixXd& F = stacked_F;
  Eigen::MatrixXd& G = stacked_G;
  F.resize(3 * (N + 1), 3);
  G.setZero(3 * (N + 1), N);
  step_product.resize(3, N);
  F.block<3, 3>(0, 0).setIdentity();
  for (int i = 1; i <= N; ++i) {
    F.block<3, 3>(3 * i, 0) = d.A * F.block<3, 3>(3 * (i - 1), 0);
    step_product.noalias() = d.A * G.block(3 * (i - 1), 0, 3, N);
    G.block(3 * i, 0, 3, N) = step_product;
    G.block<3, 1>(3 * i, i - 1) += d.B;
  }
  for (int i = 0; i <= N; ++i) {
    F_pos.row(i) = F.row(3 * i);
    F_vel.row(i) = F.row(3 * i + 1);
    F_acc.row(i) = F.row(3 * i + 2);
    G_pos.row(i) = G.row(3 * i);
    G_vel.row(i) = G.row(3 * i + 1);
    G_acc.row(i) = G.row(3 * i + 2);
  }
  const double w2 = omega * omega;
  F_cop = F_pos - F_acc / w2;  // (7.2b)
  G_cop = G_pos - G_acc / w2;
  F_cp = F_pos + F_vel / omega;  // (7.50)
  G_cp = G_pos + G_vel / omega;
}

}  // namespace safewalk::planner
