// safewalk::planner — the line-search SQP baseline (Algorithm 2 of N.
// Bohórquez Dorante, "Design of safe control laws for the locomotion of
// biped robots", PhD thesis, Université Grenoble Alpes, 2018, (6.14)-(6.22);
// docs/safe_sqp.md): the QP of (7.57) at an iterate z_k with the plain
// linearization of the nonlinear constraints, and the merit function phi_1
// (6.17) it is searched on.
//
// The constraints are the rows SqpProblem writes for a point box at z_k's
// tau and yaws (the exact constraints of that tau and those yaws, linear in
// the accelerations and feet), plus their first-order terms in tau and in
// each yaw (central differences of the rows' values at z_k): not the safe
// rows of a box, so an iterate meets the constraints only to the
// linearization's error. The step row (7.16c) at a point is the nearer of
// the two inner corners of the foot (its offset dd(|theta_j -
// theta_{j-1}|) has a kink where the feet are parallel): the QP carries
// both corners' rows, each smooth, linearized at z_k. The objective is SqpProblem's Gauss-Newton
// objective (6.14)-(6.15) at z_k, built on the period's box, which also
// bounds tau and the yaws.
#pragma once

#include "sqp_problem.hpp"

#include "safewalk/solver/lexls.hpp"

#include <Eigen/Dense>

#include <vector>

namespace safewalk::planner {

/// The point box of z's own tau and yaws (J = z's footstep variables).
SqpBox point_box(const SqpProblem& p, const Eigen::VectorXd& z);
/// ||F||^2 / 2 of an objective level at z: its rows' distances to their bounds.
double objective_value(const solver::Level& objective, const Eigen::VectorXd& z);
/// f(z) (7.55): the objective of a build at z on `box` (z inside it), exact at z.
double objective_at(SqpProblem& p, const PeriodData& d, double phase_tau, const SqpBox& box, const Eigen::VectorXd& z);

class LineSearchModel {
 public:
  /// What phi_1 (6.17) reads at one point: f = ||F||^2 / 2 of the objective
  /// level, and the violation c^- of the hard level (level 0), the sum of
  /// its rows' violations (||c^-||_1) and the largest (||c^-||_inf).
  struct Values {
    double f = 0.0;
    double l1 = 0.0;
    double worst = 0.0;
  };

  /// The QP at z (its tau and yaws inside `box`). Values of z after it:
  /// values().
  void linearize(SqpProblem& p, const RobotParams& robot, const PeriodData& d, double phase_tau, const SqpBox& box,
                 const Eigen::VectorXd& z);
  const solver::Problem& qp() const { return qp_; }
  const Values& values() const { return at_z_; }
  /// grad f(z_k)^T step of the last linearization.
  double objective_slope(const Eigen::VectorXd& step) const;

  /// f and c^- at z (inside `box`); keeps the hard level of z for correction().
  Values evaluate(SqpProblem& p, const PeriodData& d, double phase_tau, const SqpBox& box, const Eigen::VectorXd& z);

  /// The second-order correction (6.22) for the trial point of the last
  /// evaluate(): p_hat = -A^T (A A^T)^{-1} c_W(trial), W the hard rows and
  /// simple bounds held at a bound in `active` (the QP's answer), A their
  /// rows in the last linearization. false when W is empty.
  bool correction(const SqpProblem& p, const RobotParams& robot, const solver::ActiveSet& active,
                  const Eigen::VectorXd& trial, Eigen::VectorXd& p_hat) const;

 private:
  // Adds to qp_'s constraint levels the first-order term of variable `var`
  // (rows built at z with `var` moved by -h and +h).
  void add_derivative(SqpProblem& p, const PeriodData& d, double phase_tau, const Eigen::VectorXd& z, int var,
                      double h);

  // Level 0's step rows (sample >= 1) as the rows of the two inner
  // corners of their foot, linearized at z_k (the second corner appended).
  void split_steps(const SqpProblem& p, const RobotParams& robot, const Eigen::VectorXd& z);

  struct Corner {
    int row = 0, foot = 0;
    double cx = 0.0;
  };
  std::vector<Corner> corners_;  // level 0's corner rows of the last linearization
  solver::Problem qp_;
  solver::Problem base_;  // the point build at z_k (constraint levels)
  Eigen::VectorXd z_k_;
  Eigen::VectorXd residual_;  // F(z_k): the objective level's residuals
  Values at_z_;
  solver::Level trial_hard_;  // the hard level of the last evaluate()'s point
};

}  // namespace safewalk::planner
