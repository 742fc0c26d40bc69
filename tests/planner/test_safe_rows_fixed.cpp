// The safe rows on a point box (tau = 0.1 s, every future foot at the
// support foot's yaw) are the rows of today's fixed-timing problem
// (problem.hpp) in other variables: for random plans, every constraint of
// both has the same slack (row value minus bound), the jerks and footsteps of
// ProblemBuilder converted into accelerations and the constant parts s0_j of
// the feet.
#include "problem.hpp"
#include "safe_rows.hpp"
#include "timing_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>

using namespace safewalk::planner;

namespace {

RowKind fixed_kind(SafeRowKind k) {
  switch (k) {
    case SafeRowKind::CopX: return RowKind::CopX;
    case SafeRowKind::CopY: return RowKind::CopY;
    case SafeRowKind::ComX: return RowKind::ComX;
    case SafeRowKind::ComY: return RowKind::ComY;
    case SafeRowKind::Step: return RowKind::Step;
    case SafeRowKind::TermX: return RowKind::TermX;
    case SafeRowKind::TermY: return RowKind::TermY;
    case SafeRowKind::Obstacle: return RowKind::Obstacle;
    case SafeRowKind::Person: return RowKind::Person;
    case SafeRowKind::Jerk: break;
  }
  return RowKind::JerkX;
}

}  // namespace

TEST(SafeRowsOnAPoint, AreTheFixedTimingRows) {
  PlannerConfig cfg;
  cfg.mpc.reach_speed = 0.0;  // every person row written
  cfg.mpc.jerk_unit = 1.0;    // jerk variables in m/s^3
  const int N = cfg.mpc.horizon_samples, Ns = cfg.mpc.samples_per_step;
  const double tau = cfg.mpc.tau;
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  int compared = 0;
  for (int elapsed = 0; elapsed < Ns; ++elapsed) {
    PeriodData d;
    d.x0x = AxisState(0.02, 0.3, 0.1);
    d.x0y = AxisState(-0.01, 0.05, -0.2);
    d.support.position = Vec2(0.05, 0.04);
    d.support.theta = 0.3;
    d.support.side = elapsed % 2 ? Side::Right : Side::Left;
    d.step_elapsed = elapsed * tau;
    d.active_horizon = N;
    d.velocity_ref.assign(N + 1, Vec2(0.5, 0));
    d.obstacles.assign(N + 1, SampleHalfspace{true, Vec2(0.6, 0.8), -1.0});
    PredictedPerson p;
    p.active = true;
    p.position = Vec2(3, 0.2);
    p.velocity = Vec2(-0.5, 0.1);
    p.radius = 0.4;
    p.normals.assign(N + 1, Vec2(-1, 0.1).normalized());
    d.people = {p};
    d.position_uncertainty = 0.15;
    d.velocity_uncertainty = 0.1;
    ProblemBuilder b(cfg, Hierarchy::TimeMitigation, 1);
    b.build(d);

    SafeLayout layout(N, Ns, elapsed);
    SafeRowsInput in;
    in.x0x = d.x0x;
    in.x0y = d.x0y;
    in.support = d.support;
    in.tau = {tau, tau};
    in.theta.assign(static_cast<std::size_t>(layout.future_feet()), Interval{0.3, 0.3});
    in.obstacles = d.obstacles;
    SafePerson m;
    m.position = p.position;
    m.velocity = p.velocity;
    m.d0 = cfg.robot.robot_radius + p.radius + d.position_uncertainty + cfg.crowd.safety_margin;
    m.dv = d.velocity_uncertainty;
    m.normals = p.normals;
    in.people = {m};
    SafeRows rows;
    build_safe_rows(cfg.robot, layout, in, rows);
    ASSERT_EQ(layout.future_feet(), b.footsteps_used(d.step_elapsed));

    // Where each row of today's problem is: (kind, sample, slot) -> (level, row).
    std::map<std::tuple<RowKind, int, int>, std::pair<int, int>> fixed;
    for (std::size_t l = 0; l < b.tags().size(); ++l)
      for (std::size_t r = 0; r < b.tags()[l].size(); ++r) {
        const RowTag& t = b.tags()[l][r];
        fixed[{t.kind, t.sample, t.slot}] = {static_cast<int>(l), static_cast<int>(r)};
      }
    const TimingPrediction T(N, cfg.robot.omega());
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd x(b.num_variables());
      for (int k = 0; k < x.size(); ++k) x(k) = (k < 2 * N ? 5.0 : 0.5) * u(rng);
      // The same plan in the safe rows' variables.
      Eigen::VectorXd y = Eigen::VectorXd::Zero(layout.num_variables());
      for (int axis = 0; axis < 2; ++axis) {
        double acc = (axis == 0 ? d.x0x : d.x0y)(2);
        for (int i = 1; i <= N; ++i) y(layout.acc_var(i, axis)) = acc += tau * x(axis * N + i - 1);
      }
      for (int j = 1; j <= layout.future_feet(); ++j)
        for (int axis = 0; axis < 2; ++axis) {
          const AxisState& x0 = axis == 0 ? d.x0x : d.x0y;
          const Eigen::VectorXd a = y.segment(axis * N, N);
          double centroid = 0.0;
          int count = 0;
          for (int i = 1; i <= N; ++i)
            if (layout.foot_at(i) == j) centroid += T.cop.value(i, x0, a, tau), ++count;
          y(layout.foot_var(j, axis)) = x(b.step_var(j, axis)) - centroid / count;
        }
      const Eigen::VectorXd safe_values = rows.A * y;
      for (int r = 0; r < rows.A.rows(); ++r) {
        const SafeRowTag& t = rows.tags[static_cast<std::size_t>(r)];
        if (std::isinf(rows.lb(r)) && std::isinf(rows.ub(r))) continue;  // free
        const auto where = fixed.find({fixed_kind(t.kind), t.sample, t.kind == SafeRowKind::Person ? t.slot : 0});
        ASSERT_NE(where, fixed.end()) << "sample " << t.sample << " kind " << static_cast<int>(t.kind);
        const auto& L = b.problem().levels[static_cast<std::size_t>(where->second.first)];
        const int fr = where->second.second;
        const double value = L.A.row(fr).dot(x);
        ASSERT_EQ(std::isinf(L.lb(fr)), std::isinf(rows.lb(r)));
        ASSERT_EQ(std::isinf(L.ub(fr)), std::isinf(rows.ub(r)));
        if (!std::isinf(rows.lb(r))) {
          EXPECT_NEAR(safe_values(r) - rows.lb(r), value - L.lb(fr), 1e-11);
        }
        if (!std::isinf(rows.ub(r))) {
          EXPECT_NEAR(rows.ub(r) - safe_values(r), L.ub(fr) - value, 1e-11);
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 1000);
}
