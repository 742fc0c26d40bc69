// The safe rows of Safe SQP (safe_rows.hpp): plans that satisfy them satisfy
// the nonlinear constraints of (7.57) for every sampling period tau and every
// foot yaw theta on grids inside the box: CoP in the rotated foot (7.11a),
// CoM in the rotated kinematic region (7.11b), step placement (7.11c) and the
// two feet apart when they rotate with respect to each other, the capture
// point in the last foot (7.54), the jerk bound, the distance to people with
// the growing radius D_0 + D_v i tau (7.36)-(7.37), obstacle halfspaces.
// The states are integrated here (constant jerk), not taken from the
// planner's matrices. Also: the approximations are not vacuous (share of
// exactly feasible points and plans that the safe rows accept, printed), and
// the same check catches the rows of the box centre alone.
#include "constant_jerk.hpp"
#include "safe_rows.hpp"

#include "safewalk/solver/lexls.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace safewalk::planner;

namespace {

constexpr int kN = 18;
constexpr int kNs = 8;
constexpr double kTauCentre = 0.1;        // s
constexpr double kMaxRelative = 0.5235987755982988;  // 30 degrees, rad
constexpr double kMaxJerk = 40.0;         // m/s^3
constexpr int kTauGrid = 11;              // tau values checked, ends included
constexpr int kThetaGrid = 9;             // yaws checked per foot box, ends included
constexpr double kSafeTolerance = 1e-9;   // the acceptance bound of the nonlinear violation
constexpr double kDeg = 3.14159265358979323846 / 180.0;

Vec2 ex(double t) { return {std::cos(t), std::sin(t)}; }
Vec2 ey(double t) { return {-std::sin(t), std::cos(t)}; }

struct Scenario {
  RobotParams robot;
  SafeLayout layout{kN, kNs, 0};
  SafeRowsInput in;
};

// A robot on its left foot, walking forward (yaw theta_0) at about 0.25 m/s,
// turning `turn` rad per step; two people walking towards it and one wall.
Scenario make_scenario(std::mt19937_64& rng, double tau_width, double theta_width, bool crowd) {
  std::uniform_real_distribution<double> u(-1, 1);
  Scenario s;
  s.layout = SafeLayout(kN, kNs, static_cast<int>((u(rng) + 1) * 0.5 * (kNs - 1) + 0.5));
  SafeRowsInput& in = s.in;
  const double theta0 = 0.5 * u(rng), turn = 0.15 * u(rng);
  in.support.position = Vec2(0.2 * u(rng), 0.1 + 0.2 * u(rng));
  in.support.theta = theta0;
  in.support.side = Side::Left;
  const Vec2 c0 = in.support.position + 0.05 * u(rng) * ex(theta0) - (0.08 + 0.03 * u(rng)) * ey(theta0);
  const Vec2 v0 = (0.25 + 0.1 * u(rng)) * ex(theta0) + 0.05 * u(rng) * ey(theta0);
  in.x0x = AxisState(c0.x(), v0.x(), 0.3 * u(rng));
  in.x0y = AxisState(c0.y(), v0.y(), 0.3 * u(rng));
  in.tau = {kTauCentre - 0.5 * tau_width, kTauCentre + 0.5 * tau_width};
  for (int j = 1; j <= s.layout.future_feet(); ++j) {
    const double centre = theta0 + j * turn;
    in.theta.push_back({centre - 0.5 * theta_width, centre + 0.5 * theta_width});
  }
  in.max_relative_rotation = kMaxRelative;
  in.max_jerk = kMaxJerk;
  in.obstacles.assign(kN + 1, SampleHalfspace{});
  if (crowd) {
    for (int k = 0; k < 2; ++k) {
      SafePerson p;
      p.position = c0 + (2.6 + 0.5 * u(rng)) * ex(theta0 + 0.6 * u(rng));
      p.velocity = 0.3 * ex(theta0 + 3.14159 + 0.3 * u(rng));
      p.d0 = 0.5 + 0.5 + 0.05 + 0.01;
      p.dv = 0.1;
      p.normals.assign(kN + 1, Vec2::Zero());
      for (int i = 1; i <= kN; ++i) {
        const Vec2 m = p.position + i * kTauCentre * p.velocity, c = c0 + i * kTauCentre * v0;
        p.normals[static_cast<std::size_t>(i)] = (c - m).normalized();
      }
      in.people.push_back(p);
    }
    const Vec2 n = ey(theta0 + 0.3 * u(rng));
    for (int i = 1; i <= kN; ++i) in.obstacles[static_cast<std::size_t>(i)] = {true, n, n.dot(c0) - 0.45};
  }
  return s;
}

// A plan feasible for the safe rows: the closest point to a random target
// (a lexicographic problem: the rows, then the target). False when the safe
// rows cannot all hold.
bool feasible_plan(const SafeRows& rows, std::mt19937_64& rng, Eigen::VectorXd& x) {
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = static_cast<int>(rows.A.cols());
  safewalk::solver::Problem problem;
  problem.num_variables = n;
  problem.levels.resize(2);
  problem.levels[0].A = rows.A;
  problem.levels[0].lb = rows.lb;
  problem.levels[0].ub = rows.ub;
  Eigen::VectorXd target(n);
  for (int k = 0; k < n; ++k) target(k) = (k < 2 * kN ? 1.5 : 0.1) * u(rng);
  problem.levels[1].A = Eigen::MatrixXd::Identity(n, n);
  problem.levels[1].lb = target;
  problem.levels[1].ub = target;
  safewalk::solver::LexLsSolver solver;
  const auto& r = solver.solve(problem);
  x = r.x;
  return r.info.status == safewalk::solver::Status::Solved && r.violation[0].lpNorm<Eigen::Infinity>() <= 1e-12;
}

// Largest violation of the safe rows at x.
double row_violation(const SafeRows& rows, const Eigen::VectorXd& x) {
  const Eigen::VectorXd ax = rows.A * x;
  double worst = 0.0;
  for (int r = 0; r < ax.size(); ++r) worst = std::max({worst, rows.lb(r) - ax(r), ax(r) - rows.ub(r)});
  return worst;
}

double box_violation(const Vec2& r, double hx, double ylo, double yhi) {
  return std::max({0.0, std::abs(r.x()) - hx, ylo - r.y(), r.y() - yhi});
}

struct Worst {
  double value = 0.0;
  const char* what = "";
  void add(double v, const char* w) {
    if (v > value) {
      value = v;
      what = w;
    }
  }
};

std::vector<double> grid(const Interval& box, int points) {
  if (box.collapsed()) return {box.lo};
  std::vector<double> g;
  for (int k = 0; k < points; ++k) g.push_back(box.lo + box.width() * k / (points - 1));
  return g;
}

// The largest violation of the nonlinear constraints by the plan x, over the
// grids of tau and of the yaws of `boxes` (the yaws of the future feet; foot 0
// has the support foot's yaw).
Worst grid_violation(const Scenario& s, const Eigen::VectorXd& x, const Interval& tau_box,
                          const std::vector<Interval>& boxes) {
  const RobotParams& R = s.robot;
  const SafeLayout& L = s.layout;
  const SafeRowsInput& in = s.in;
  const int J = L.future_feet();
  const double w2 = R.omega() * R.omega();
  Worst worst;
  std::vector<Interval> theta{{in.support.theta, in.support.theta}};
  theta.insert(theta.end(), boxes.begin(), boxes.end());
  const auto side = [&](int j) { return j % 2 == 0 ? in.support.side : other(in.support.side); };
  const double hl = 0.5 * R.foot_length, hw = 0.5 * R.foot_width;
  for (const double tau : grid(tau_box, kTauGrid)) {
    const auto sx = test::integrate_constant_jerk(in.x0x, x.segment(0, kN), tau);
    const auto sy = test::integrate_constant_jerk(in.x0y, x.segment(kN, kN), tau);
    std::vector<Vec2> c(kN + 1), p(kN + 1), xi(kN + 1);
    for (int i = 0; i <= kN; ++i) {
      c[i] = Vec2(sx.c[i], sy.c[i]);
      p[i] = c[i] - Vec2(sx.a[i], sy.a[i]) / w2;
      xi[i] = c[i] + Vec2(sx.v[i], sy.v[i]) / R.omega();
    }
    // The feet: the support foot, then s0_j + the CoP centroid of step j (7.29)-(7.32).
    std::vector<Vec2> foot(J + 1, in.support.position);
    for (int j = 1; j <= J; ++j) {
      Vec2 sum = Vec2::Zero();
      int count = 0;
      for (int i = 1; i <= kN; ++i)
        if (L.foot_at(i) == j) sum += p[i], ++count;
      foot[j] = Vec2(x(L.foot_var(j, 0)), x(L.foot_var(j, 1))) + sum / count;
    }
    for (int i = 1; i <= kN; ++i) {
      const int j = L.foot_at(i);
      const bool left = side(j) == Side::Left;
      for (const double t : grid(theta[j], kThetaGrid)) {
        const Vec2 rp(ex(t).dot(p[i] - foot[j]), ey(t).dot(p[i] - foot[j]));
        worst.add(box_violation(rp, hl, -hw, hw), "CoP in the foot (7.11a)");
        const Vec2 rc(ex(t).dot(c[i] - foot[j]), ey(t).dot(c[i] - foot[j]));
        worst.add(box_violation(rc, 0.5 * R.stride_L, left ? -R.stride_W : 0.0, left ? 0.0 : R.stride_W),
                  "CoM in its region (7.11b)");
        if (i == kN) {
          const Vec2 rx(ex(t).dot(xi[i] - foot[j]), ey(t).dot(xi[i] - foot[j]));
          worst.add(box_violation(rx, hl, -hw, hw), "capture point in the last foot (7.54)");
        }
      }
      if (j >= 1 && L.foot_at(i - 1) == j - 1) {
        const bool prev_left = side(j - 1) == Side::Left;
        const double gap = R.foot_width + R.d0;
        for (const double tp : grid(theta[j - 1], kThetaGrid)) {
          const double lateral = ey(tp).dot(foot[j] - foot[j - 1]);
          worst.add(prev_left ? lateral + gap : gap - lateral, "step placement (7.11c)");
          for (const double tj : grid(theta[j], kThetaGrid)) {
            if (std::abs(tj - tp) > in.max_relative_rotation + 1e-12) continue;
            for (const double cx : {-hl, hl})
              for (const double cy : {-hw, hw}) {
                const Vec2 corner = foot[j] + cx * ex(tj) + cy * ey(tj);
                const double y = ey(tp).dot(corner - foot[j - 1]);
                worst.add(prev_left ? y + hw + R.d0 : hw + R.d0 - y, "feet apart (7.16c)");
              }
          }
        }
      }
      const double ax = sx.a[i] - sx.a[i - 1], ay = sy.a[i] - sy.a[i - 1];
      worst.add(std::max(std::abs(ax), std::abs(ay)) / tau - in.max_jerk, "jerk bound");
      for (const SafePerson& m : in.people) {
        const Vec2 mi = m.position + i * tau * m.velocity;
        worst.add(m.d0 + m.dv * i * tau - (c[i] - mi).norm(), "person distance (7.36)");
      }
      const SampleHalfspace& h = in.obstacles[static_cast<std::size_t>(i)];
      if (h.active) worst.add(h.offset - h.normal.dot(c[i]), "obstacle halfspace");
    }
  }
  return worst;
}

// G (6.44) of the library at a random point of the box whose consecutive
// yaws differ by at most max_relative_rotation (7.57h), as on the grids.
double violation_at_random_point(const Scenario& s, const Eigen::VectorXd& x, const Interval& tau_box,
                                 const std::vector<Interval>& boxes, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<double> theta;
  bool turns_ok = false;
  while (!turns_ok) {
    theta.clear();
    turns_ok = true;
    double previous = s.in.support.theta;
    for (const Interval& b : boxes) {
      theta.push_back(b.lo + b.width() * unit(rng));
      turns_ok &= std::abs(theta.back() - previous) <= s.in.max_relative_rotation;
      previous = theta.back();
    }
  }
  return nonlinear_violation(s.robot, s.layout, s.in, x, tau_box.lo + tau_box.width() * unit(rng), theta);
}

}  // namespace

TEST(SafeRows, SizesDoNotDependOnTheBox) {
  std::mt19937_64 rng(1);
  Scenario s = make_scenario(rng, 0.0, 0.0, true);
  SafeRows a, b;
  build_safe_rows(s.robot, s.layout, s.in, a);
  s.in.tau = {0.09, 0.11};
  for (auto& t : s.in.theta) t = {t.lo - 0.2, t.hi + 0.2};
  build_safe_rows(s.robot, s.layout, s.in, b);
  EXPECT_EQ(a.A.rows(), b.A.rows());
  EXPECT_EQ(a.A.cols(), s.layout.num_variables());
  // Collapsed box: control points 1, 2 and the second angle are free rows.
  int free_a = 0, free_b = 0;
  for (int r = 0; r < a.A.rows(); ++r) free_a += std::isinf(a.lb(r)) && std::isinf(a.ub(r));
  for (int r = 0; r < b.A.rows(); ++r) free_b += std::isinf(b.lb(r)) && std::isinf(b.ub(r));
  EXPECT_GT(free_a, free_b);
}

TEST(SafeRows, FeasiblePlansMeetTheNonlinearConstraintsOnTheWholeBox) {
  std::mt19937_64 rng(2024);
  // (N_s dtau, dtheta) of the thesis's tables 8.7-8.9, and wider.
  const double widths[][2] = {{0.0, 0.0}, {0.04, 0.0}, {0.0, 30 * kDeg}, {0.08, 30 * kDeg}, {0.16, 60 * kDeg}};
  for (const auto& w : widths) {
    int plans = 0;
    double worst = 0.0, worst_rows = 0.0;
    const char* what = "";
    for (int trial = 0; trial < 60; ++trial) {
      const Scenario s = make_scenario(rng, w[0] / kNs, w[1], trial % 2 == 0);
      SafeRows rows;
      build_safe_rows(s.robot, s.layout, s.in, rows);
      Eigen::VectorXd x;
      if (!feasible_plan(rows, rng, x)) continue;
      ++plans;
      worst_rows = std::max(worst_rows, row_violation(rows, x));
      const Worst v = grid_violation(s, x, s.in.tau, s.in.theta);
      if (v.value > worst) worst = v.value, what = v.what;
      for (int k = 0; k < 5; ++k)  // the library's G agrees: 0 anywhere in the box
        EXPECT_LE(violation_at_random_point(s, x, s.in.tau, s.in.theta, rng), kSafeTolerance);
    }
    std::printf("N_s dtau %.2f s, dtheta %2.0f deg: %d feasible plans, worst nonlinear violation %.2e (%s), rows %.1e\n",
                w[0], w[1] / kDeg, plans, worst, what, worst_rows);
    EXPECT_GE(plans, 30) << "too few plans to say anything";
    EXPECT_LE(worst, kSafeTolerance) << what;
  }
}

// The check above can fail: the exact rows of the box centre alone (tau and
// each yaw at the centre, no shrink) give plans that leave the constraints
// elsewhere in the box.
TEST(SafeRows, RowsOfTheCentreAloneAreViolatedInTheBox) {
  std::mt19937_64 rng(77);
  const double tau_width = 0.08 / kNs, theta_width = 30 * kDeg;
  constexpr double kGridSlack = 5e-3;  // m: between grid points a violation grows by at most this here
  double worst = 0.0, worst_g = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const Scenario s = make_scenario(rng, tau_width, theta_width, trial % 2 == 0);
    Scenario centre = s;
    centre.in.tau = {kTauCentre, kTauCentre};
    for (auto& t : centre.in.theta) t = {0.5 * (t.lo + t.hi), 0.5 * (t.lo + t.hi)};
    SafeRows rows;
    build_safe_rows(centre.robot, centre.layout, centre.in, rows);
    Eigen::VectorXd x;
    if (!feasible_plan(rows, rng, x)) continue;
    EXPECT_LE(grid_violation(centre, x, centre.in.tau, centre.in.theta).value, kSafeTolerance);  // exact there
    const double on_grid = grid_violation(s, x, s.in.tau, s.in.theta).value;
    worst = std::max(worst, on_grid);
    // The library's G at points of the box: never more than the grid's worst
    // (by more than the grids' spacing lets it), and it finds violations too.
    for (int k = 0; k < 20; ++k) {
      const double g = violation_at_random_point(s, x, s.in.tau, s.in.theta, rng);
      worst_g = std::max(worst_g, g);
      EXPECT_LE(g, on_grid + kGridSlack);
    }
  }
  EXPECT_GT(worst_g, 1e-3);
  std::printf("rows of the centre alone, box N_s dtau 0.08 s x dtheta 30 deg: worst violation %.2e\n", worst);
  EXPECT_GT(worst, 1e-3);
}

// Not vacuous: of random plans near a feasible one that meet the nonlinear
// constraints on the whole box (on the grids), the share the safe rows accept.
TEST(SafeRows, AcceptAShareOfTheExactlyFeasiblePlans) {
  const double widths[][2] = {{0.0, 0.0}, {0.04, 0.0}, {0.0, 10 * kDeg}, {0.0, 30 * kDeg}, {0.08, 30 * kDeg}};
  constexpr double kPerturbation = 0.01;  // m/s^2 and m, per variable
  constexpr int kProjections = 8;
  for (const auto& w : widths) {
    std::mt19937_64 rng(99);
    std::normal_distribution<double> z(0.0, 1.0);
    int exact = 0, accepted = 0;
    for (int trial = 0; trial < 20; ++trial) {
      const Scenario s = make_scenario(rng, w[0] / kNs, w[1], false);
      SafeRows rows;
      build_safe_rows(s.robot, s.layout, s.in, rows);
      // An inner point: the mean of projections of random targets (the safe set is convex).
      Eigen::VectorXd x = Eigen::VectorXd::Zero(rows.A.cols()), plan;
      int found = 0;
      for (int k = 0; k < kProjections; ++k)
        if (feasible_plan(rows, rng, plan)) x += plan, ++found;
      if (found == 0) continue;
      x /= found;
      for (int k = 0; k < 100; ++k) {
        Eigen::VectorXd y = x;
        for (int v = 0; v < y.size(); ++v) y(v) += kPerturbation * z(rng);
        if (grid_violation(s, y, s.in.tau, s.in.theta).value > 0.0) continue;
        ++exact;
        accepted += row_violation(rows, y) <= 0.0;
      }
    }
    std::printf("N_s dtau %.2f s, dtheta %2.0f deg: the safe rows accept %d of %d exactly feasible plans (%.0f%%)\n",
                w[0], w[1] / kDeg, accepted, exact, exact ? 100.0 * accepted / exact : 0.0);
    EXPECT_GT(exact, 0);
    EXPECT_GT(accepted, 0);
    if (w[0] == 0.0 && w[1] == 0.0) {
      EXPECT_EQ(accepted, exact);  // a point box: the rows are the constraints
    }
  }
}

// The rotated polytopes alone: points of the exact intersection over the yaw
// box (checked on a fine grid) that the rows at both end angles accept.
TEST(SafeRows, RotatedPolytopesAcceptAShareOfTheExactIntersection) {
  const RobotParams R;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  constexpr int kFine = 61;
  for (const double deg : {0.0, 10.0, 30.0, 60.0}) {
    const double width = deg * kDeg, kappa = rotation_shrink(width);
    const Interval box{-0.5 * width, 0.5 * width};
    int exact_foot = 0, safe_foot = 0, exact_com = 0, safe_com = 0;
    double worst = 0.0;
    for (int k = 0; k < 20000; ++k) {
      const Vec2 r(0.5 * R.foot_length * u(rng), 0.5 * R.foot_width * u(rng));
      const Vec2 q(0.5 * R.stride_L * u(rng), 0.5 * R.stride_W * (u(rng) + 1));  // right foot: lateral [0, W]
      bool in_foot = true, in_com = true, row_foot = true, row_com = true;
      for (const double t : grid(box, kFine)) {
        in_foot &= box_violation({ex(t).dot(r), ey(t).dot(r)}, 0.5 * R.foot_length, -0.5 * R.foot_width,
                                 0.5 * R.foot_width) <= 0.0;
        in_com &= box_violation({ex(t).dot(q), ey(t).dot(q)}, 0.5 * R.stride_L, 0.0, R.stride_W) <= 0.0;
      }
      for (const double t : {box.lo, box.hi}) {
        row_foot &= box_violation({ex(t).dot(r), ey(t).dot(r)}, 0.5 * kappa * R.foot_length,
                                  -0.5 * kappa * R.foot_width, 0.5 * kappa * R.foot_width) <= 0.0;
        row_com &= box_violation({ex(t).dot(q), ey(t).dot(q)}, 0.5 * R.stride_L, 0.0, kappa * R.stride_W) <= 0.0;
      }
      // Accepted by the rows: inside for every angle of the fine grid.
      if (row_foot || row_com)
        for (const double t : grid(box, kFine)) {
          if (row_foot)
            worst = std::max(worst, box_violation({ex(t).dot(r), ey(t).dot(r)}, 0.5 * R.foot_length,
                                                  -0.5 * R.foot_width, 0.5 * R.foot_width));
          if (row_com)
            worst = std::max(worst, box_violation({ex(t).dot(q), ey(t).dot(q)}, 0.5 * R.stride_L, 0.0, R.stride_W));
        }
      exact_foot += in_foot;
      safe_foot += in_foot && row_foot;
      exact_com += in_com;
      safe_com += in_com && row_com;
    }
    std::printf("dtheta %2.0f deg: foot rows accept %.0f%% of the exact intersection, CoM rows %.0f%%\n", deg,
                100.0 * safe_foot / exact_foot, 100.0 * safe_com / exact_com);
    EXPECT_LE(worst, 1e-12);
    EXPECT_GT(safe_foot, 0);
    EXPECT_GT(safe_com, 0);
  }
}

TEST(SafeRows, StepOffsetGrowsWithTheRelativeRotationUpToItsPeak) {
  const RobotParams R;
  EXPECT_EQ(step_offset_increase(R.foot_length, R.foot_width, 0.0), 0.0);
  // 30 degrees: (0.24 - 0.14 tan 15 deg) sin 30 deg / 2.
  EXPECT_NEAR(step_offset_increase(R.foot_length, R.foot_width, 30 * kDeg),
              (0.24 - 0.14 * std::tan(15 * kDeg)) * 0.5 / 2, 1e-15);
  // Brute force: the corners of a foot rotated by a, placed laterally at
  // w + d0 + dd(A) for every a <= A, stay beyond w/2 + d0.
  for (const double A : {10.0, 30.0, 59.0, 60.0, 80.0}) {
    const double dd = step_offset_increase(R.foot_length, R.foot_width, A * kDeg);
    double worst = -1.0;
    for (int k = 0; k <= 1000; ++k) {
      const double a = A * kDeg * k / 1000;
      const double lowest = R.foot_width + R.d0 + dd - 0.5 * R.foot_length * std::sin(a) -
                            0.5 * R.foot_width * std::cos(a);
      worst = std::max(worst, 0.5 * R.foot_width + R.d0 - lowest);
    }
    EXPECT_LE(worst, 1e-15) << A << " degrees";
  }
}

// On a point box the library's G (6.44) is the violation the test computes
// by its own integration, for any plan.
TEST(SafeRows, NonlinearViolationOnAPointIsTheTestsOwn) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const Scenario s = make_scenario(rng, 0.0, 0.0, trial % 2 == 0);
    Eigen::VectorXd x(s.layout.num_variables());
    for (int k = 0; k < x.size(); ++k) x(k) = (k < 2 * kN ? 2.0 : 0.05) * u(rng);
    std::vector<double> theta;
    for (const Interval& b : s.in.theta) theta.push_back(b.lo);
    const double g = nonlinear_violation(s.robot, s.layout, s.in, x, s.in.tau.lo, theta);
    EXPECT_NEAR(g, grid_violation(s, x, s.in.tau, s.in.theta).value, 1e-12);
    EXPECT_GT(g, 0.0);
  }
}
