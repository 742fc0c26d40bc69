#include "timing_model.hpp"

namespace safewalk::planner {

Eigen::Vector3d TauPolynomials::coefficients(int i, const AxisState& x0, const Eigen::Ref<const Eigen::VectorXd>& a) const {
  Eigen::Vector3d q;
  for (int k = 0; k < kTauCoefficients; ++k) q(k) = F[k].row(i).dot(x0) + G[k].row(i).dot(a);
  return q;
}

double TauPolynomials::value(int i, const AxisState& x0, const Eigen::Ref<const Eigen::VectorXd>& a, double tau) const {
  const Eigen::Vector3d q = coefficients(i, x0, a);
  return q(0) + tau * (q(1) + tau * q(2));
}

namespace {

// Index of a_0 in the initial state (c_0, c_dot_0, a_0).
constexpr int kAcc0 = 2;

TauPolynomials zero_polynomials(int N) {
  TauPolynomials q;
  for (int k = 0; k < kTauCoefficients; ++k) {
    q.F[k] = Eigen::MatrixXd::Zero(N + 1, 3);
    q.G[k] = Eigen::MatrixXd::Zero(N + 1, N);
  }
  return q;
}

// Writes the linear form `w` over (a_0, a_1, .., a_N) into coefficient k of row i.
void put(TauPolynomials& q, int k, int i, const Eigen::RowVectorXd& w) {
  q.F[k](i, kAcc0) += w(0);
  q.G[k].row(i) += w.tail(w.size() - 1);
}

TauPolynomials combine(const TauPolynomials& x, double wx, const TauPolynomials& y, double wy) {
  TauPolynomials q;
  for (int k = 0; k < kTauCoefficients; ++k) {
    q.F[k] = wx * x.F[k] + wy * y.F[k];
    q.G[k] = wx * x.G[k] + wy * y.G[k];
  }
  return q;
}

}  // namespace

TimingPrediction::TimingPrediction(int N_, double omega_) : N(N_), omega(omega_) {
  pos = zero_polynomials(N);
  vel = zero_polynomials(N);
  acc = zero_polynomials(N);
  // Linear forms over (a_0 .. a_N) of V_i and P_i.
  Eigen::RowVectorXd V = Eigen::RowVectorXd::Zero(N + 1), P = Eigen::RowVectorXd::Zero(N + 1);
  for (int i = 0; i <= N; ++i) {
    if (i > 0) {
      P += V;  // V_{i-1}
      P(i - 1) += 2.0 / 6.0;
      P(i) += 1.0 / 6.0;
      V(i - 1) += 0.5;  // the trapezoid over [i-1, i]
      V(i) += 0.5;
    }
    pos.F[0](i, 0) = 1.0;                    // c_0
    pos.F[1](i, 1) = static_cast<double>(i); // i c_dot_0
    put(pos, 2, i, P);
    vel.F[0](i, 1) = 1.0;  // c_dot_0
    put(vel, 1, i, V);
    Eigen::RowVectorXd unit = Eigen::RowVectorXd::Zero(N + 1);
    unit(i) = 1.0;
    put(acc, 0, i, unit);  // a_i
  }
  cop = combine(pos, 1.0, acc, -1.0 / (omega * omega));  // (7.2b)
  cp = combine(pos, 1.0, vel, 1.0 / omega);              // (7.50)
}

}  // namespace safewalk::planner
