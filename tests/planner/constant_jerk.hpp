// Test support: the CoM of one axis with a piecewise-linear acceleration
// through a_0 .. a_N (constant jerk (a_i - a_{i-1}) / tau over [i-1, i]),
// integrated interval by interval in closed form. Independent of the
// planner's prediction matrices.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace safewalk::planner::test {

struct AxisStates {
  std::vector<double> c, v, a;  ///< samples 0..N
};

inline AxisStates integrate_constant_jerk(const Eigen::Vector3d& x0, const Eigen::VectorXd& a, double tau) {
  AxisStates s;
  double c = x0(0), v = x0(1), acc = x0(2);
  s.c.push_back(c);
  s.v.push_back(v);
  s.a.push_back(acc);
  for (int i = 1; i <= a.size(); ++i) {
    const double jerk = (a(i - 1) - acc) / tau;
    c += v * tau + acc * tau * tau / 2 + jerk * tau * tau * tau / 6;
    v += acc * tau + jerk * tau * tau / 2;
    acc += jerk * tau;
    s.c.push_back(c);
    s.v.push_back(v);
    s.a.push_back(acc);
  }
  return s;
}

}  // namespace safewalk::planner::test
