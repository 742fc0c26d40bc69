// safewalk::planner — the safe linear rows of Safe SQP (thesis chapter 6,
// (6.33)-(6.35), and sections 7.4-7.5): linear rows in the accelerations and
// the constant parts of the future feet that, when they hold, make the
// nonlinear constraints of (7.57) hold for EVERY sampling period tau in a box
// [tau_lo, tau_hi] and every yaw theta_j of foot j in its box
// [theta_lo_j, theta_hi_j]. tau and theta appear only in the coefficients of
// the rows (their end points), never as variables. docs/safe_sqp.md gives the
// design and the proofs of the three approximations used:
//   - duration (7.18)-(7.35), Appendix A: a quadratic q(tau) on [tau_lo,
//     tau_hi] lies in the convex hull of its Bernstein control points
//         b0 = q(tau_lo), b1 = q0 + q1 (tau_lo + tau_hi)/2 + q2 tau_lo tau_hi,
//         b2 = q(tau_hi)
//     so a convex constraint met by b0, b1, b2 is met by q(tau) for all tau;
//   - rotation (7.13)-(7.17): a direction e(theta) with theta in a box of
//     width dtheta is alpha e(theta_lo) + beta e(theta_hi), alpha, beta >= 0,
//     1 <= alpha + beta <= 1 / kappa, kappa = cos(dtheta / 2); so the rows
//     are written at both end angles: the bounds of the foot box and the
//     outer side of the CoM region shrunk by kappa; the CoM region's inner
//     side (at 0), its forward size (the lateral rows keep the CoM on one
//     side) and the step placement's positive lower bound as they are;
//   - feet that rotate with respect to each other (7.16c): the step offset
//     w + d0 + dd(a), dd(a) = (l - w tan(a/2)) sin(a) / 2 for a relative
//     rotation up to a, keeps the two foot rectangles d0 apart.
//
// Variables (n = 2N + 2J): x = (a_x[1..N], a_y[1..N], s0_x[1..J], s0_y[1..J]).
// Foot j >= 1 is s_j(tau) = s0_j + s1_j(tau), s1_j the centroid of the CoP
// over the samples of step j (7.29)-(7.32); foot 0 is the support foot, fixed.
#pragma once

#include "problem.hpp"
#include "timing_model.hpp"

#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"

#include <cstdint>
#include <vector>

namespace safewalk::planner {

/// A closed interval [lo, hi] (a box side of the trust region).
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  double width() const { return hi - lo; }
  /// A point: the rows of its other end (tau: control points 1, 2; theta:
  /// the second angle) are written free.
  bool collapsed() const { return !(hi > lo); }
};

/// The Bernstein control points of a quadratic q(tau) = q0 + q1 tau + q2 tau^2
/// on [lo, hi] as a linear map of its coefficients: b = M (q0, q1, q2)
/// (Appendix A: the Bernstein change of basis after the affine change of
/// variable tau = lo + (hi - lo) tau').
Eigen::Matrix3d bernstein_matrix(const Interval& tau);

/// The control points (b0, b1, b2) of sample i of an output as affine maps
/// of the variables of one axis: b = F x_0 + G a (F 3 x 3, G 3 x N).
struct ControlPoints {
  Eigen::Matrix3d F;
  Eigen::MatrixXd G;
};
ControlPoints control_points(const TauPolynomials& q, int i, const Interval& tau);

/// kappa = cos(dtheta / 2): the shrink of the foot box (7.16a) and of the
/// CoM region's lateral size (7.16b) for a yaw box of width dtheta (rad).
double rotation_shrink(double width);
/// dd of (7.16c): the extra lateral offset that keeps two feet rotated by up
/// to `relative_rotation` (rad) apart, max over [0, relative_rotation] of
/// (l - w tan(a/2)) sin(a) / 2 (it grows up to a = atan(l / w), 59.7 degrees
/// for the 0.24 x 0.14 m foot).
double step_offset_increase(double foot_length, double foot_width, double relative_rotation);

/// A person over the horizon: m_i(tau) = position + i tau velocity, at
/// distance at least D(i tau) = d0 + dv i tau from the CoM (7.36)-(7.37),
/// through the fixed normal of (C.7) (normals[i], i = 1..N, unit, from the
/// person towards the robot).
struct SafePerson {
  bool active = true;  ///< false: a slot without a person, its rows free
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  double d0 = 0.0;  ///< D_robot + D_person + D_p (+ margin), m
  double dv = 0.0;  ///< D_v, m/s
  std::vector<Vec2> normals;
};

/// Everything the safe rows of one problem depend on.
struct SafeRowsInput {
  AxisState x0x = AxisState::Zero(), x0y = AxisState::Zero();  ///< (c, c_dot, c_ddot) at sample 0
  Footstep support;              ///< foot 0: position, yaw, side
  Interval tau{0.1, 0.1};        ///< the duration box
  std::vector<Interval> theta;   ///< yaw box of each future foot 1..J (size J)
  double max_relative_rotation = 0.0;  ///< |theta_j - theta_{j-1}| bound, rad
  double max_jerk = 0.0;         ///< |(a_i - a_{i-1}) / tau| bound per axis, m/s^3; 0 = none
  bool terminal = true;          ///< (7.54): xi_N in the last foot
  int active_horizon = 0;        ///< samples constrained (the deferrable stop's shorter horizon):
                                 ///< the rows of later samples are free, but for the jerk bound; 0 = N.
                                 ///< (7.54) applies at the last constrained sample
  std::vector<SafePerson> people;
  std::vector<SampleHalfspace> obstacles;  ///< n . c_i >= offset per sample 1..N (index i), or empty
};

/// Which nonlinear constraint a safe row stands for.
enum class SafeRowKind : std::uint8_t { CopX, CopY, ComX, ComY, Step, TermX, TermY, Jerk, Obstacle, Person };

/// Where a row comes from: sample, kind, control point (0..2), end angle
/// (0 = theta_lo, 1 = theta_hi), axis (jerk rows) or person slot.
struct SafeRowTag {
  std::int16_t sample = 0;
  SafeRowKind kind = SafeRowKind::CopX;
  std::int8_t point = 0;
  std::int8_t angle = 0;
  std::int16_t slot = 0;
};

/// lb <= A x <= ub, one tag per row. A free row is all zeros with infinite bounds.
struct SafeRows {
  Eigen::MatrixXd A;
  Eigen::VectorXd lb, ub;
  std::vector<SafeRowTag> tags;
};

/// The footstep schedule and the variable layout for a horizon of N samples,
/// N_s samples per step, `elapsed` samples already spent on the support foot.
struct SafeLayout {
  int N = 0;
  int samples_per_step = 0;
  int elapsed = 0;
  SafeLayout(int N, int samples_per_step, int elapsed);
  int future_feet() const { return foot_at(N); }  ///< J
  int num_variables() const { return 2 * N + 2 * future_feet(); }
  /// Foot on the ground at sample i (0 = support foot): floor((elapsed + i)
  /// / N_s), never below 0 (a negative `elapsed` keeps the support foot
  /// longer than one step).
  int foot_at(int i) const;
  /// Number of samples 1..N on foot j.
  int samples_on(int j) const;
  int acc_var(int i, int axis) const { return axis * N + (i - 1); }  ///< a_i, i = 1..N
  int foot_var(int j, int axis) const { return 2 * N + axis * future_feet() + (j - 1); }  ///< s0_j, j = 1..J
};

/// A planar quadratic in tau over the variables: row a * 3 + k (axis a,
/// coefficient k of 1, tau, tau^2) of `rows` and `constant`.
struct SafeQuadratic {
  Eigen::Matrix<double, 6, Eigen::Dynamic> rows;
  Eigen::Matrix<double, 6, 1> constant = Eigen::Matrix<double, 6, 1>::Zero();
};

/// What build_safe_rows and nonlinear_violation compute on the way, kept
/// between calls so that a caller with fixed sizes (the Safe SQP period)
/// does not allocate: the timing prediction of the layout's N and omega,
/// the feet as quadratics, scratch. Sized by the first call of a layout.
struct SafeRowsWorkspace {
  TimingPrediction pred;
  std::vector<SafeQuadratic> feet;  ///< s_j(tau), j = 0..J
  SafeQuadratic out, com, rel, tmp;
  std::vector<Vec2> foot_points;  ///< nonlinear_violation: the feet at its tau
  Eigen::VectorXd ax, ay;         ///< nonlinear_violation: the accelerations per axis
  /// Sizes everything for `layout` and omega (no allocation when unchanged).
  void fit(const SafeLayout& layout, double omega);
};

/// Writes the safe rows of `in` into `out` (sized by the layout and the
/// number of people and obstacles; the same sizes for every box: rows of a
/// collapsed interval end are free; an inactive person's rows are free).
/// `robot` gives the foot, the CoM region, the feet separation and omega;
/// `layout` the footstep schedule (the samples already spent on the support
/// foot). With `ws` a call of unchanged sizes does not allocate.
void build_safe_rows(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in, SafeRows& out);
void build_safe_rows(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in, SafeRows& out,
                     SafeRowsWorkspace& ws);

/// The nonlinear violation G of (6.44) at one point of the box: the largest
/// violation (m; the jerk bound in m/s^3, the relative rotation in rad) by
/// the plan x (the safe rows' variables) of the constraints the safe rows
/// stand for, at the period `tau` and the yaws `theta` of the future feet
/// (size J): CoP (7.11a), CoM (7.11b), step placement (7.11c), the two feet
/// apart, |theta_j - theta_{j-1}| <= max_relative_rotation, the capture
/// point (7.54), the jerk bound, people (7.36), obstacles. 0 when all hold.
double nonlinear_violation(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in,
                           const Eigen::VectorXd& x, double tau, const std::vector<double>& theta);
double nonlinear_violation(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in,
                           const Eigen::VectorXd& x, double tau, const std::vector<double>& theta,
                           SafeRowsWorkspace& ws);

}  // namespace safewalk::planner
