#include "safe_rows.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace safewalk::planner {

Eigen::Matrix3d bernstein_matrix(const Interval& tau) {
  const double lo = tau.lo, h = tau.hi - tau.lo;
  // Appendix A: coefficients in tau' = (tau - lo) / h, then the Bernstein basis.
  Eigen::Matrix3d normalized;
  normalized << 1.0, lo, lo * lo,  //
      0.0, h, 2.0 * h * lo,        //
      0.0, 0.0, h * h;
  Eigen::Matrix3d to_bernstein;
  to_bernstein << 1.0, 0.0, 0.0,  //
      1.0, 0.5, 0.0,              //
      1.0, 1.0, 1.0;
  return to_bernstein * normalized;
}

ControlPoints control_points(const TauPolynomials& q, int i, const Interval& tau) {
  const Eigen::Matrix3d M = bernstein_matrix(tau);
  const int N = static_cast<int>(q.G[0].cols());
  ControlPoints b{Eigen::Matrix3d::Zero(), Eigen::MatrixXd::Zero(3, N)};
  for (int k = 0; k < kTauCoefficients; ++k) {
    b.F += M.col(k) * q.F[k].row(i);
    b.G += M.col(k) * q.G[k].row(i);
  }
  return b;
}

double rotation_shrink(double width) { return std::cos(0.5 * width); }

double step_offset_increase(double foot_length, double foot_width, double relative_rotation) {
  const double a = std::min(relative_rotation, std::atan2(foot_length, foot_width));  // where dd peaks
  if (a <= 0.0) return 0.0;
  return 0.5 * (foot_length - foot_width * std::tan(0.5 * a)) * std::sin(a);
}

SafeLayout::SafeLayout(int N_, int samples_per_step_, int elapsed_)
    : N(N_), samples_per_step(samples_per_step_), elapsed(elapsed_) {}

int SafeLayout::foot_at(int i) const {
  const int k = elapsed + i;
  // floor division (k may be negative while the robot settles on its foot)
  const int j = k >= 0 ? k / samples_per_step : -((-k + samples_per_step - 1) / samples_per_step);
  return std::max(0, j);
}

int SafeLayout::samples_on(int j) const {
  int count = 0;
  for (int i = 1; i <= N; ++i)
    if (foot_at(i) == j) ++count;
  return count;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kAngles = 2;  // theta_lo, theta_hi
// Rows per sample: CoP and CoM (2 directions x 3 points x 2 angles each),
// step (3 x 2), terminal (2 x 3 x 2, used at i = N), jerk (one per axis),
// obstacle (3), each person (3).
constexpr int kBoxRows = 2 * kTauCoefficients * kAngles;
constexpr int kStepRows = kTauCoefficients * kAngles;
constexpr int kJerkRows = 2;

using Quadratic = SafeQuadratic;
constexpr int kQuadraticRows = 2 * kTauCoefficients;  // rows of a SafeQuadratic: axis a, coefficient k at a * 3 + k
constexpr int qrow(int axis, int k) { return axis * kTauCoefficients + k; }

void clear(Quadratic& q) {
  q.rows.setZero();
  q.constant.setZero();
}

void add(Quadratic& to, const Quadratic& from, double w) {
  for (int a = 0; a < 2; ++a)
    for (int k = 0; k < kTauCoefficients; ++k) {
      to.rows.row(qrow(a, k)) += w * from.rows.row(qrow(a, k));
      to.constant(qrow(a, k)) += w * from.constant(qrow(a, k));
    }
}

class Writer {
 public:
  Writer(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in, SafeRows& out,
         SafeRowsWorkspace& ws)
      : R_(robot), L_(layout), in_(in), out_(out), ws_(ws), pred_(ws.pred), n_(layout.num_variables()),
        M_(bernstein_matrix(in.tau)) {}

  void run() {
    const int N = L_.N;
    const int P = static_cast<int>(in_.people.size());
    const int per_sample = 2 * kBoxRows + kStepRows + kJerkRows + kTauCoefficients * (1 + P);
    const int rows = N * per_sample + kBoxRows;
    out_.A.setZero(rows, n_);
    out_.lb.setConstant(rows, -kInf);
    out_.ub.setConstant(rows, kInf);
    out_.tags.assign(static_cast<std::size_t>(rows), SafeRowTag{});
    const int J = L_.future_feet();
    for (int j = 0; j <= J; ++j) foot(j, ws_.feet[static_cast<std::size_t>(j)]);
    const int horizon = in_.active_horizon > 0 ? in_.active_horizon : N;
    for (int i = 1; i <= N; ++i) {
      const int first = row_;
      write_sample(i);
      if (i > horizon) free_rows_but_jerk(first, row_);
    }
    if (in_.terminal) write_terminal(horizon);
    else
      for (int k = 0; k < kBoxRows; ++k) tag_free(SafeRowKind::TermX, N);
  }

 private:
  // Output q (of the timing prediction) at sample i, both axes, into s.
  void state(const TauPolynomials& q, int i, Quadratic& s) const {
    clear(s);
    const AxisState* x0[2] = {&in_.x0x, &in_.x0y};
    for (int a = 0; a < 2; ++a)
      for (int k = 0; k < kTauCoefficients; ++k) {
        s.constant(qrow(a, k)) = q.F[k].row(i).dot(*x0[a]);
        s.rows.row(qrow(a, k)).segment(a * L_.N, L_.N) = q.G[k].row(i);
      }
  }

  // s_j(tau): the support foot's fixed position, or s0_j + the CoP centroid of step j.
  void foot(int j, Quadratic& s) const {
    clear(s);
    if (j == 0) {
      for (int a = 0; a < 2; ++a) s.constant(qrow(a, 0)) = in_.support.position(a);
      return;
    }
    const int count = L_.samples_on(j);
    for (int i = 1; i <= L_.N; ++i)
      if (L_.foot_at(i) == j) {
        state(pred_.cop, i, ws_.tmp);
        add(s, ws_.tmp, 1.0 / count);
      }
    for (int a = 0; a < 2; ++a) s.rows(qrow(a, 0), L_.foot_var(j, a)) += 1.0;
  }

  const Quadratic& foot_of(int j) const { return ws_.feet[static_cast<std::size_t>(j)]; }

  Interval theta_of(int j) const {
    if (j == 0) return {in_.support.theta, in_.support.theta};
    return in_.theta[static_cast<std::size_t>(j - 1)];
  }
  Side side_of(int j) const { return (j % 2 == 0) ? in_.support.side : other(in_.support.side); }

  // Row r := control point p of the scalar e . v(tau) (+ extra tau^1
  // coefficient) moved to [lo, hi] (its constant out of the bounds).
  void point(int r, const Quadratic& v, const Vec2& e, int p, double lo, double hi, double extra_linear = 0.0) {
    auto row = out_.A.row(r);
    row.setZero();
    double constant = 0.0;
    for (int k = 0; k < kTauCoefficients; ++k) {
      const double m = M_(p, k);
      for (int a = 0; a < 2; ++a) {
        row += (m * e(a)) * v.rows.row(qrow(a, k));
        constant += (m * e(a)) * v.constant(qrow(a, k));
      }
    }
    constant += M_(p, 1) * extra_linear;
    out_.lb(r) = lo - constant;
    out_.ub(r) = hi - constant;
  }

  int next(SafeRowKind kind, int i, int p, int angle, int slot) {
    const int r = row_++;
    out_.tags[static_cast<std::size_t>(r)] = {static_cast<std::int16_t>(i), kind, static_cast<std::int8_t>(p),
                                              static_cast<std::int8_t>(angle), static_cast<std::int16_t>(slot)};
    return r;
  }
  void tag_free(SafeRowKind kind, int i) { next(kind, i, 0, 0, 0); }
  // Rows first..last-1 free, the jerk bound's kept.
  void free_rows_but_jerk(int first, int last) {
    for (int r = first; r < last; ++r) {
      if (out_.tags[static_cast<std::size_t>(r)].kind == SafeRowKind::Jerk) continue;
      out_.A.row(r).setZero();
      out_.lb(r) = -kInf;
      out_.ub(r) = kInf;
    }
  }

  // A control point of a collapsed interval end duplicates point 0 (or angle 0): free.
  bool used(int p, int angle, const Interval& theta) const {
    return (p == 0 || !in_.tau.collapsed()) && (angle == 0 || !theta.collapsed());
  }

  // lo <= e . b_p <= hi for every control point b_p of v and e = e(theta) at both ends of `theta`.
  void write_points(SafeRowKind kind, int i, const Quadratic& v, const Interval& theta, bool lateral, double lo,
                    double hi, int slot = 0) {
    for (int angle = 0; angle < kAngles; ++angle) {
      const double t = angle == 0 ? theta.lo : theta.hi;
      const Vec2 e = lateral ? Vec2(-std::sin(t), std::cos(t)) : Vec2(std::cos(t), std::sin(t));
      for (int p = 0; p < kTauCoefficients; ++p) {
        const int r = next(kind, i, p, angle, slot);
        if (!used(p, angle, theta)) continue;
        point(r, v, e, p, lo, hi);
      }
    }
  }

  // The foot box (7.16a) of foot j for the output `out` (CoP, capture point).
  void write_foot_box(SafeRowKind kx, SafeRowKind ky, int i, const Quadratic& out, int j) {
    Quadratic& rel = ws_.rel;
    rel.rows = out.rows;
    rel.constant = out.constant;
    add(rel, foot_of(j), -1.0);
    const Interval theta = theta_of(j);
    const double kappa = rotation_shrink(theta.width());
    const double hl = 0.5 * kappa * R_.foot_length, hw = 0.5 * kappa * R_.foot_width;
    write_points(kx, i, rel, theta, false, -hl, hl);
    write_points(ky, i, rel, theta, true, -hw, hw);
  }

  void write_sample(int i) {
    const int j = L_.foot_at(i);
    Quadratic& c = ws_.com;
    state(pred_.pos, i, c);
    state(pred_.cop, i, ws_.out);
    write_foot_box(SafeRowKind::CopX, SafeRowKind::CopY, i, ws_.out, j);
    // (7.16b) the CoM region: forward size as it is, lateral size shrunk, inward of foot j.
    Quadratic& rel = ws_.rel;
    rel.rows = c.rows;
    rel.constant = c.constant;
    add(rel, foot_of(j), -1.0);
    const Interval theta = theta_of(j);
    const double W = rotation_shrink(theta.width()) * R_.stride_W;
    const bool left = side_of(j) == Side::Left;
    write_points(SafeRowKind::ComX, i, rel, theta, false, -0.5 * R_.stride_L, 0.5 * R_.stride_L);
    write_points(SafeRowKind::ComY, i, rel, theta, true, left ? -W : 0.0, left ? 0.0 : W);
    write_step(i, j);
    write_jerk(i);
    write_obstacle(i, c);
    for (std::size_t k = 0; k < in_.people.size(); ++k) write_person(i, c, static_cast<int>(k));
  }

  // (7.16c) the step that starts at sample i: foot j on the other side of
  // foot j-1, laterally at least w + d0 + dd away in the frame of j-1.
  void write_step(int i, int j) {
    if (j < 1 || L_.foot_at(i - 1) != j - 1) {
      for (int k = 0; k < kStepRows; ++k) tag_free(SafeRowKind::Step, i);
      return;
    }
    Quadratic& rel = ws_.rel;
    rel.rows = foot_of(j).rows;
    rel.constant = foot_of(j).constant;
    add(rel, foot_of(j - 1), -1.0);
    const Interval prev = theta_of(j - 1), cur = theta_of(j);
    const double turn = std::max(std::abs(cur.hi - prev.lo), std::abs(cur.lo - prev.hi));
    const double gap =
        R_.foot_width + R_.d0 +
        step_offset_increase(R_.foot_length, R_.foot_width, std::min(turn, in_.max_relative_rotation));
    const bool left = side_of(j - 1) == Side::Left;
    write_points(SafeRowKind::Step, i, rel, prev, true, left ? -kInf : gap, left ? -gap : kInf);
  }

  // |a_i - a_{i-1}| <= max_jerk tau_lo: the jerk bound for every tau >= tau_lo.
  void write_jerk(int i) {
    for (int a = 0; a < 2; ++a) {
      const int r = next(SafeRowKind::Jerk, i, 0, 0, a);
      if (in_.max_jerk <= 0.0) continue;
      const double bound = in_.max_jerk * in_.tau.lo;
      out_.A(r, L_.acc_var(i, a)) = 1.0;
      double constant = 0.0;
      if (i > 1) out_.A(r, L_.acc_var(i - 1, a)) = -1.0;
      else constant = -(a == 0 ? in_.x0x : in_.x0y)(2);
      out_.lb(r) = -bound - constant;
      out_.ub(r) = bound - constant;
    }
  }

  void write_obstacle(int i, const Quadratic& c) {
    const bool active = static_cast<int>(in_.obstacles.size()) > i && in_.obstacles[static_cast<std::size_t>(i)].active;
    for (int p = 0; p < kTauCoefficients; ++p) {
      const int r = next(SafeRowKind::Obstacle, i, p, 0, 0);
      if (!active || !used(p, 0, in_.tau)) continue;
      const SampleHalfspace& h = in_.obstacles[static_cast<std::size_t>(i)];
      point(r, c, h.normal, p, h.offset, kInf);
    }
  }

  // (7.38)-(7.40) with the normal of (C.7): n . (c_i(tau) - m_i(tau)) - dv i tau >= d0.
  void write_person(int i, const Quadratic& c, int slot) {
    const SafePerson& m = in_.people[static_cast<std::size_t>(slot)];
    Quadratic& rel = ws_.rel;
    if (m.active) {
      rel.rows = c.rows;
      rel.constant = c.constant;
      for (int a = 0; a < 2; ++a) {
        rel.constant(qrow(a, 0)) -= m.position(a);
        rel.constant(qrow(a, 1)) -= i * m.velocity(a);
      }
    }
    for (int p = 0; p < kTauCoefficients; ++p) {
      const int r = next(SafeRowKind::Person, i, p, 0, slot);
      if (!m.active || !used(p, 0, in_.tau)) continue;
      point(r, rel, m.normals[static_cast<std::size_t>(i)], p, m.d0, kInf, -m.dv * i);
    }
  }

  // (7.54) the capture point at the last constrained sample i in the foot on
  // the ground then (its box shrunk as the CoP's).
  void write_terminal(int i) {
    state(pred_.cp, i, ws_.out);
    write_foot_box(SafeRowKind::TermX, SafeRowKind::TermY, i, ws_.out, L_.foot_at(i));
  }

  const RobotParams& R_;
  const SafeLayout& L_;
  const SafeRowsInput& in_;
  SafeRows& out_;
  SafeRowsWorkspace& ws_;
  const TimingPrediction& pred_;
  int n_;
  Eigen::Matrix3d M_;
  int row_ = 0;
};

}  // namespace

void SafeRowsWorkspace::fit(const SafeLayout& layout, double omega) {
  if (pred.N != layout.N || pred.omega != omega) pred = TimingPrediction(layout.N, omega);
  const int n = layout.num_variables();
  const std::size_t feet_count = static_cast<std::size_t>(layout.future_feet() + 1);
  if (feet.size() < feet_count) feet.resize(feet_count);
  for (SafeQuadratic* q : {&out, &com, &rel, &tmp}) q->rows.resize(kQuadraticRows, n);
  for (SafeQuadratic& q : feet) q.rows.resize(kQuadraticRows, n);
  if (foot_points.size() < feet_count) foot_points.resize(feet_count);
  ax.resize(layout.N);
  ay.resize(layout.N);
}

void build_safe_rows(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in, SafeRows& out) {
  SafeRowsWorkspace ws;
  build_safe_rows(robot, layout, in, out, ws);
}

void build_safe_rows(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in, SafeRows& out,
                     SafeRowsWorkspace& ws) {
  ws.fit(layout, robot.omega());
  Writer(robot, layout, in, out, ws).run();
}

namespace {

// How far r leaves [-hx, hx] x [ylo, yhi] (0 inside).
double outside_box(const Vec2& r, double hx, double ylo, double yhi) {
  return std::max({0.0, std::abs(r.x()) - hx, ylo - r.y(), r.y() - yhi});
}

}  // namespace

double nonlinear_violation(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in,
                           const Eigen::VectorXd& x, double tau, const std::vector<double>& theta) {
  SafeRowsWorkspace ws;
  return nonlinear_violation(robot, layout, in, x, tau, theta, ws);
}

double nonlinear_violation(const RobotParams& robot, const SafeLayout& layout, const SafeRowsInput& in,
                           const Eigen::VectorXd& x, double tau, const std::vector<double>& theta,
                           SafeRowsWorkspace& ws) {
  const int N = layout.N, J = layout.future_feet();
  ws.fit(layout, robot.omega());
  const TimingPrediction& pred = ws.pred;
  Eigen::VectorXd& ax = ws.ax;
  Eigen::VectorXd& ay = ws.ay;
  ax = x.segment(0, N);
  ay = x.segment(N, N);
  const auto at = [&](const TauPolynomials& q, int i) {
    return Vec2(q.value(i, in.x0x, ax, tau), q.value(i, in.x0y, ay, tau));
  };
  std::vector<Vec2>& foot = ws.foot_points;
  foot[0] = in.support.position;
  for (int j = 1; j <= J; ++j) {
    Vec2 sum = Vec2::Zero();
    int count = 0;
    for (int i = 1; i <= N; ++i)
      if (layout.foot_at(i) == j) sum += at(pred.cop, i), ++count;
    foot[static_cast<std::size_t>(j)] = Vec2(x(layout.foot_var(j, 0)), x(layout.foot_var(j, 1))) + sum / count;
  }
  const auto yaw = [&](int j) { return j == 0 ? in.support.theta : theta[static_cast<std::size_t>(j - 1)]; };
  const auto side = [&](int j) { return (j % 2 == 0) ? in.support.side : other(in.support.side); };
  // r in the frame of foot j.
  const auto local = [&](const Vec2& r, int j) {
    const double t = yaw(j);
    const Vec2 d = r - foot[static_cast<std::size_t>(j)];
    return Vec2(std::cos(t) * d.x() + std::sin(t) * d.y(), -std::sin(t) * d.x() + std::cos(t) * d.y());
  };
  const double hl = 0.5 * robot.foot_length, hw = 0.5 * robot.foot_width;
  double worst = 0.0;
  for (int j = 1; j <= J; ++j) worst = std::max(worst, std::abs(yaw(j) - yaw(j - 1)) - in.max_relative_rotation);
  const int horizon = in.active_horizon > 0 ? in.active_horizon : N;
  for (int i = 1; i <= N; ++i) {
    if (in.max_jerk > 0.0) {
      const double jx = pred.acc.value(i, in.x0x, ax, tau) - pred.acc.value(i - 1, in.x0x, ax, tau);
      const double jy = pred.acc.value(i, in.x0y, ay, tau) - pred.acc.value(i - 1, in.x0y, ay, tau);
      worst = std::max(worst, std::max(std::abs(jx), std::abs(jy)) / tau - in.max_jerk);
    }
    if (i > horizon) continue;
    const int j = layout.foot_at(i);
    const bool left = side(j) == Side::Left;
    const Vec2 c = at(pred.pos, i);
    worst = std::max(worst, outside_box(local(at(pred.cop, i), j), hl, -hw, hw));
    worst = std::max(worst, outside_box(local(c, j), 0.5 * robot.stride_L, left ? -robot.stride_W : 0.0,
                                        left ? 0.0 : robot.stride_W));
    if (i == horizon && in.terminal) worst = std::max(worst, outside_box(local(at(pred.cp, i), j), hl, -hw, hw));
    if (j >= 1 && layout.foot_at(i - 1) == j - 1) {
      // (7.11c) and the corners of foot j beyond the edge of foot j-1 plus d0.
      const double sign = side(j - 1) == Side::Left ? -1.0 : 1.0;
      worst = std::max(worst, robot.foot_width + robot.d0 - sign * local(foot[static_cast<std::size_t>(j)], j - 1).y());
      const double t = yaw(j);
      const Vec2 ex(std::cos(t), std::sin(t)), ey(-std::sin(t), std::cos(t));
      for (const double cx : {-hl, hl})
        for (const double cy : {-hw, hw}) {
          const Vec2 corner = foot[static_cast<std::size_t>(j)] + cx * ex + cy * ey;
          worst = std::max(worst, hw + robot.d0 - sign * local(corner, j - 1).y());
        }
    }
    for (const SafePerson& m : in.people)
      if (m.active) worst = std::max(worst, m.d0 + m.dv * i * tau - (c - (m.position + i * tau * m.velocity)).norm());
    if (static_cast<int>(in.obstacles.size()) > i && in.obstacles[static_cast<std::size_t>(i)].active) {
      const SampleHalfspace& h = in.obstacles[static_cast<std::size_t>(i)];
      worst = std::max(worst, h.offset - h.normal.dot(c));
    }
  }
  return worst;
}

}  // namespace safewalk::planner
