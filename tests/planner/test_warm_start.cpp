// The warm-start memory of a hierarchy: what a solve remembers, and how the
// next solve's guess is shifted from it by the samples and steps elapsed.
#include "closed_loop.hpp"
#include "warm_start.hpp"

#include <gtest/gtest.h>

using namespace safewalk::planner;
using namespace safewalk::planner::test;
using safewalk::solver::Bound;

namespace {

// A state the first solve builds its rows from (the tags are those rows').
PeriodData standing_period(const PlannerConfig& cfg) {
  PeriodData d;
  const RobotState s = standing_state();
  d.x0x = AxisState(s.com.x(), 0.0, 0.0);
  d.x0y = AxisState(s.com.y(), 0.0, 0.0);
  d.support = s.support;
  d.velocity_ref.assign(cfg.mpc.horizon_samples + 1, Vec2(0.3, 0.0));
  d.obstacles.assign(cfg.mpc.horizon_samples + 1, SampleHalfspace{});
  return d;
}

// A remembered state per row tag that tells the tags apart.
Bound bound_for(const RowTag& t) {
  return static_cast<Bound>(1 + (t.sample * 7 + static_cast<int>(t.kind) * 3 + t.slot) % 3);
}

// A synthetic solve result for the rows of `b`: bound_for(tag) per row, x(k) = k.
safewalk::solver::Result synthetic_result(const ProblemBuilder& b) {
  safewalk::solver::Result r;
  const auto& tags = b.tags();
  r.active_set.rows.resize(tags.size());
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (const RowTag& t : tags[l]) r.active_set.rows[l].push_back(bound_for(t));
  r.x = Eigen::VectorXd::LinSpaced(b.num_variables(), 0.0, b.num_variables() - 1.0);
  return r;
}

}  // namespace

TEST(WarmStart, ShiftsTheRememberedActiveSetAndXBySamplesAndSteps) {
  const PlannerConfig cfg = default_config();
  const int person_slots = 4;
  HierarchySolver hs(cfg, Hierarchy::PassiveSafety, person_slots);
  PeriodData d = standing_period(cfg);
  EXPECT_FALSE(hs.has_memory());
  hs.solve(d, cfg.mpc.horizon_samples, SolveClock{0.0, 0.0});  // builds the rows (and their tags)
  const ProblemBuilder& b = hs.builder();
  const int N = b.horizon(), J = b.footstep_variables();
  hs.remember(synthetic_result(b), SolveClock{0.0, 0.0});
  ASSERT_TRUE(hs.has_memory());

  const int shift = 2, foot_shift = 1;
  hs.prepare_warm_start(shift, foot_shift);
  const auto& tags = b.tags();
  int checked = 0;
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (std::size_t k = 0; k < tags[l].size(); ++k) {
      RowTag from = tags[l][k];
      if (from.sample == 0) from.slot = static_cast<std::int16_t>(std::min(from.slot + foot_shift, J));  // pins
      else from.sample = static_cast<std::int16_t>(std::min(from.sample + shift, N));  // entering: sample N's
      ASSERT_EQ(hs.warm_set().rows[l][k], bound_for(from))
          << "level " << l << " row " << k << ": " << to_string(tags[l][k].kind) << " at sample " << tags[l][k].sample;
      ++checked;
    }
  EXPECT_GT(checked, 10 * N);
  const Eigen::VectorXd& x = hs.warm_x();
  for (int axis = 0; axis < 2; ++axis) {
    for (int i = 0; i < N; ++i)
      EXPECT_EQ(x(axis * N + i), static_cast<double>(axis * N + std::min(i + shift, N - 1))) << i;
    for (int j = 1; j <= J; ++j)
      EXPECT_EQ(x(b.step_var(j, axis)), static_cast<double>(b.step_var(std::min(j + foot_shift, J), axis)));
  }
  EXPECT_EQ(hs.warm_guess(), WarmGuess::Shifted);
}

// The rows tagged by a slot index their memory by it: person slots 0..P-1,
// footstep pins 1..J. With fewer person slots than footsteps every pin must
// still keep its own remembered state.
TEST(WarmStart, EveryPinKeepsItsStateWithFewerPersonSlotsThanFootsteps) {
  const PlannerConfig cfg = default_config();
  for (const int person_slots : {0, 1, 2}) {
    HierarchySolver hs(cfg, Hierarchy::TimeMitigation, person_slots);
    PeriodData d = standing_period(cfg);
    hs.solve(d, cfg.mpc.horizon_samples, SolveClock{0.0, 0.0});
    const ProblemBuilder& b = hs.builder();
    ASSERT_LT(person_slots, b.footstep_variables());
    const safewalk::solver::Result r = synthetic_result(b);
    hs.remember(r, SolveClock{0.0, 0.0});
    hs.prepare_warm_start(0, 0);  // shift 0: every row its own remembered state
    int pins = 0;
    for (std::size_t l = 0; l < b.tags().size(); ++l)
      for (std::size_t k = 0; k < b.tags()[l].size(); ++k) {
        const RowTag& t = b.tags()[l][k];
        EXPECT_EQ(hs.warm_set().rows[l][k], r.active_set.rows[l][k])
            << person_slots << " person slots: " << to_string(t.kind) << " at sample " << t.sample << " slot "
            << t.slot;
        pins += t.kind == RowKind::UnusedX || t.kind == RowKind::UnusedY;
      }
    EXPECT_EQ(pins, 2 * b.footstep_variables());
  }
}

TEST(WarmStart, ColdWithoutMemoryOrBeyondTheHorizon) {
  const PlannerConfig cfg = default_config();
  HierarchySolver hs(cfg, Hierarchy::PassiveSafety, 0);
  PeriodData d = standing_period(cfg);
  hs.solve(d, cfg.mpc.horizon_samples, SolveClock{0.0, 0.0});
  auto all_inactive = [&] {
    for (const auto& level : hs.warm_set().rows)
      for (Bound v : level)
        if (v != Bound::Inactive) return false;
    return true;
  };
  hs.prepare_warm_start(1, 0);  // no memory yet
  EXPECT_TRUE(all_inactive());
  EXPECT_EQ(hs.warm_x().norm(), 0.0);
  // Remember a real solve: some rows are active, x is not 0.
  const auto& r = hs.solve(d, cfg.mpc.horizon_samples, SolveClock{0.0, 0.0});
  hs.remember(r, SolveClock{0.0, 0.0});
  hs.prepare_warm_start(0, 0);
  EXPECT_FALSE(all_inactive());
  EXPECT_EQ(hs.warm_x(), r.x);  // shift 0: the remembered guess as it is
  hs.prepare_warm_start(cfg.mpc.horizon_samples + 1, 0);
  EXPECT_TRUE(all_inactive());
  EXPECT_EQ(hs.warm_x().norm(), 0.0);
  hs.prepare_warm_start(-1, 0);
  EXPECT_TRUE(all_inactive());
}

namespace {

// A walk driven through one HierarchySolver, as the planner does: each
// period builds the data of the state, solves warm-started, remembers the
// solve and follows its first jerk; the next footstep becomes the support
// foot when the step ends.
class Walk {
 public:
  Walk(const PlannerConfig& cfg, Hierarchy h, int person_slots, const Vec2& velocity)
      : cfg_(cfg), hs_(cfg, h, person_slots), velocity_(velocity), s_(standing_state()) {
    d_.people.assign(person_slots, PredictedPerson{});
    for (auto& p : d_.people) p.normals.assign(cfg.mpc.horizon_samples + 1, Vec2(-1.0, 0.0));
  }

  // A person in slot 0, in view, walking beside the robot out of its reach.
  void person_beside() {
    PredictedPerson& p = d_.people.at(0);
    p.active = true;
    p.id = 7;
    p.velocity = velocity_;
    p.radius = cfg_.robot.person_radius;
    for (auto& n : p.normals) n = Vec2(0.0, -1.0);
    beside_ = true;
  }

  // One period; returns the solve (its guess is hs().warm_set()).
  const safewalk::solver::Result& period() {
    const int N = cfg_.mpc.horizon_samples;
    d_.x0x = AxisState(s_.com.x(), s_.com_velocity.x(), s_.com_acceleration.x());
    d_.x0y = AxisState(s_.com.y(), s_.com_velocity.y(), s_.com_acceleration.y());
    d_.support = s_.support;
    d_.step_elapsed = s_.step_elapsed;
    d_.velocity_ref.assign(N + 1, velocity_);
    d_.obstacles.assign(N + 1, SampleHalfspace{});
    if (beside_) d_.people[0].position = s_.com + Vec2(0.0, 0.9 * cfg_.crowd.fov);
    const SolveClock now{s_.stamp, s_.stamp - s_.step_elapsed};
    const auto& r = hs_.solve(d_, N, now);
    hs_.remember(r, now);
    const ProblemBuilder& b = hs_.builder();
    const double unit = cfg_.mpc.jerk_unit;
    AxisState x = integrate(d_.x0x, unit * r.x(0), cfg_.mpc.tau);
    AxisState y = integrate(d_.x0y, unit * r.x(N), cfg_.mpc.tau);
    s_.com = Vec2(x(0), y(0));
    s_.com_velocity = Vec2(x(1), y(1));
    s_.com_acceleration = Vec2(x(2), y(2));
    s_.stamp += cfg_.mpc.tau;
    s_.step_elapsed += cfg_.mpc.tau;
    if (s_.step_elapsed >= cfg_.mpc.step_duration() - 1e-9) {
      s_.support.position = Vec2(r.x(b.step_var(1, 0)), r.x(b.step_var(1, 1)));
      s_.support.side = other(s_.support.side);
      s_.step_elapsed = 0.0;
    }
    return r;
  }

  const HierarchySolver& hs() const { return hs_; }

 private:
  PlannerConfig cfg_;
  HierarchySolver hs_;
  Vec2 velocity_;
  RobotState s_;
  PeriodData d_;
  bool beside_ = false;
};

}  // namespace

// A walk with nobody in view settles into a cycle of two steps: once there,
// every period starts from the solve of two steps before ((8.2), (8.3)),
// and that guess is the period's final active set on every row, the rows
// entering the horizon and those of the steps that start or end included.
TEST(WarmStart, APeriodicWalkStartsFromTheExactActiveSetOfTwoStepsBefore) {
  const PlannerConfig cfg = default_config();
  constexpr int kSettle = 150;  // periods: the walk's cycle is reached (about 90)
  constexpr double kSameSolution = 1e-9;  // m and scaled jerks: the cycle's solutions agree to this [2e-14]
  const int cycle = 2 * cfg.mpc.samples_per_step;
  for (const Vec2& v : {Vec2(0.5, 0.0), Vec2(0.3, 0.1)}) {
    Walk walk(cfg, Hierarchy::Plain, 0, v);
    for (int k = 0; k < kSettle; ++k) ASSERT_EQ(walk.period().info.status, safewalk::solver::Status::Solved);
    for (int k = 0; k < 2 * cycle; ++k) {
      const auto& r = walk.period();
      ASSERT_EQ(r.info.status, safewalk::solver::Status::Solved);
      ASSERT_EQ(walk.hs().warm_guess(), WarmGuess::Periodic) << "period " << k;
      // x of two steps before, its footsteps moved with the support foot: the solution
      ASSERT_LT((walk.hs().warm_x() - r.x).lpNorm<Eigen::Infinity>(), kSameSolution) << "period " << k;
      const auto& guess = walk.hs().warm_set().rows;
      const auto& tags = walk.hs().builder().tags();
      for (std::size_t l = 0; l < tags.size(); ++l)
        for (std::size_t i = 0; i < tags[l].size(); ++i)
          ASSERT_EQ(guess[l][i], r.active_set.rows[l][i])
              << "velocity (" << v.transpose() << "), period " << k << ": " << to_string(tags[l][i].kind)
              << " at sample " << tags[l][i].sample << " slot " << tags[l][i].slot;
    }
  }
}

// Someone in view makes the walk no longer repeat: the guess is the last
// solve shifted, even when that person never constrains the robot.
TEST(WarmStart, SomeoneInViewTakesTheShiftedGuess) {
  const PlannerConfig cfg = default_config();
  Walk walk(cfg, Hierarchy::TimeMitigation, 1, Vec2(0.5, 0.0));
  walk.person_beside();
  walk.period();
  EXPECT_EQ(walk.hs().warm_guess(), WarmGuess::Cold);
  for (int k = 0; k < 150; ++k) {
    ASSERT_EQ(walk.period().info.status, safewalk::solver::Status::Solved);
    ASSERT_EQ(walk.hs().warm_guess(), WarmGuess::Shifted) << "period " << k;
  }
}
