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

}  // namespace

// With at least as many person slots as footstep variables, so that every
// row tag has its own memory entry (see HierarchySolver::index).
TEST(WarmStart, ShiftsTheRememberedActiveSetAndXBySamplesAndSteps) {
  const PlannerConfig cfg = default_config();
  const int person_slots = 4;
  HierarchySolver hs(cfg, Hierarchy::PassiveSafety, person_slots);
  PeriodData d = standing_period(cfg);
  EXPECT_FALSE(hs.has_memory());
  hs.solve(d, cfg.mpc.horizon_samples, SolveClock{0.0, 0.0});  // builds the rows (and their tags)
  const ProblemBuilder& b = hs.builder();
  const int N = b.horizon(), J = b.footstep_variables();
  ASSERT_GE(person_slots, J);

  // A synthetic solve result: bound_for(tag) per row, x(k) = k.
  safewalk::solver::Result r;
  const auto& tags = b.tags();
  r.active_set.rows.resize(tags.size());
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (const RowTag& t : tags[l]) r.active_set.rows[l].push_back(bound_for(t));
  r.x = Eigen::VectorXd::LinSpaced(b.num_variables(), 0.0, b.num_variables() - 1.0);
  hs.remember(r, SolveClock{0.0, 0.0});
  ASSERT_TRUE(hs.has_memory());

  const int shift = 2, foot_shift = 1;
  hs.prepare_warm_start(shift, foot_shift);
  int checked = 0;
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (std::size_t k = 0; k < tags[l].size(); ++k) {
      const RowTag& t = tags[l][k];
      Bound expected = Bound::Inactive;
      if (t.sample == 0) expected = bound_for(t);  // footstep pins keep their own state
      else if (t.sample + shift <= N) expected = bound_for(RowTag{static_cast<std::int16_t>(t.sample + shift), t.kind, t.slot});
      ASSERT_EQ(hs.warm_set().rows[l][k], expected)
          << "level " << l << " row " << k << ": " << to_string(t.kind) << " at sample " << t.sample;
      checked += expected != Bound::Inactive;
    }
  EXPECT_GT(checked, 10 * N);
  const Eigen::VectorXd& x = hs.warm_x();
  for (int axis = 0; axis < 2; ++axis) {
    for (int i = 0; i < N; ++i) EXPECT_EQ(x(axis * N + i), static_cast<double>(axis * N + std::min(i + shift, N - 1))) << i;
    for (int j = 1; j <= J; ++j) EXPECT_EQ(x(b.step_var(j, axis)), static_cast<double>(b.step_var(std::min(j + foot_shift, J), axis)));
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
