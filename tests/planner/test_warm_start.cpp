// The warm-start memory of a hierarchy: what a solve remembers, and how the
// next solve's guess is shifted from it by the samples and steps elapsed.
#include "closed_loop.hpp"
#include "warm_start.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <tuple>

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
  Walk(const PlannerConfig& cfg, Hierarchy h, int person_slots, const Vec2& velocity,
       ShiftedGuess guess = ShiftedGuess::AsRemembered)
      : cfg_(cfg), hs_(cfg, h, person_slots, guess), velocity_(velocity), s_(standing_state()) {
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

namespace {

// The largest violation at x of the rows of level 0 of `b` whose kind
// passes `pick`, each divided by its row's norm (0 when they hold).
template <class Pick>
double worst_row(const ProblemBuilder& b, const Eigen::VectorXd& x, Pick pick) {
  const auto& L = b.problem().levels[0];
  double worst = 0.0;
  for (int k = 0; k < L.A.rows(); ++k) {
    if (!pick(b.tags()[0][k].kind)) continue;
    const double ax = L.A.row(k).dot(x), norm = std::max(L.A.row(k).norm(), 1e-12);
    worst = std::max(worst, std::max(L.lb(k) - ax, ax - L.ub(k)) / norm);
  }
  return worst;
}

bool rest_row(RowKind k) {
  return k == RowKind::RestX || k == RowKind::RestY || k == RowKind::RestAccX || k == RowKind::RestAccY;
}
bool pin_row(RowKind k) { return k == RowKind::UnusedX || k == RowKind::UnusedY; }

}  // namespace

// The stopping continuations' completed guess: after a solve that held the
// rest state at its end, the jerks entering the horizon keep it at rest;
// a footstep the problem pins is at its pin; a footstep newly placed within
// the horizon is where the gait puts it. Over a walk of Hierarchy 1 (rest
// at N), every shifted guess meets the new problem's rest rows, pins and
// step placement (7.11c); the guess as remembered does not.
TEST(WarmStart, TheCompletedGuessMeetsTheRestPinAndPlacementRowsOfTheNewProblem) {
  const PlannerConfig cfg = default_config();
  constexpr double kMet = 1e-9;          // m (per unit row norm): a row met by the guess
  constexpr double kViolated = 1e-3;     // the guess as remembered leaves rows violated by more
  constexpr int kPeriods = 60;           // 7.5 steps of the walk from rest, before it repeats
  const auto step_row = [](RowKind k) { return k == RowKind::Step; };
  double remembered_rest = 0.0, remembered_pin = 0.0, remembered_step = 0.0;
  int checked = 0;
  Walk completed(cfg, Hierarchy::PassiveSafety, 0, Vec2(0.4, 0.0), ShiftedGuess::Completed);
  Walk remembered(cfg, Hierarchy::PassiveSafety, 0, Vec2(0.4, 0.0));
  for (int k = 0; k < kPeriods; ++k) {
    ASSERT_EQ(completed.period().info.status, safewalk::solver::Status::Solved);
    ASSERT_EQ(remembered.period().info.status, safewalk::solver::Status::Solved);
    if (completed.hs().warm_guess() != WarmGuess::Shifted) continue;
    const ProblemBuilder& b = completed.hs().builder();
    const Eigen::VectorXd& x = completed.hs().warm_x();
    EXPECT_LT(worst_row(b, x, rest_row), kMet) << "period " << k;
    EXPECT_LT(worst_row(b, x, pin_row), kMet) << "period " << k;
    EXPECT_LT(worst_row(b, x, step_row), kMet) << "period " << k;
    ++checked;
    if (remembered.hs().warm_guess() != WarmGuess::Shifted) continue;
    const ProblemBuilder& br = remembered.hs().builder();
    const Eigen::VectorXd& xr = remembered.hs().warm_x();
    remembered_rest = std::max(remembered_rest, worst_row(br, xr, rest_row));
    remembered_pin = std::max(remembered_pin, worst_row(br, xr, pin_row));
    remembered_step = std::max(remembered_step, worst_row(br, xr, step_row));
  }
  EXPECT_GT(checked, kPeriods / 2);
  EXPECT_GT(remembered_rest, kViolated);
  EXPECT_GT(remembered_pin, kViolated);
  EXPECT_GT(remembered_step, kViolated);
}

// solve_from: the people-aware stopping continuation starts from the
// plan's solve. Its sample i is the plan's sample i + 1 (it starts at the
// plan's samples[1], one tau later): the guess's jerks are the plan's
// shifted by one, so that the guess's CoM from samples[1] retraces the
// plan's, and each row takes the state of the plan's row of the same
// kind and slot one sample later. A source of another layout is not used.
TEST(WarmStart, AContinuationBorrowsThePlansSolveShiftedByOneSample) {
  const PlannerConfig cfg = default_config();
  const int N = cfg.mpc.horizon_samples, slots = 2;
  const double tau = cfg.mpc.tau, unit = cfg.mpc.jerk_unit;
  constexpr double kSameTrajectory = 1e-9;  // m
  HierarchySolver plan_solver(cfg, Hierarchy::TimeMitigation, slots);
  HierarchySolver stop_solver(cfg, Hierarchy::PassiveSafety, slots, ShiftedGuess::Completed);
  // More person slots than footsteps: a memory table of another stride.
  HierarchySolver other_layout(cfg, Hierarchy::TimeMitigation, slots + 3);

  // A period walking at 0.4 m/s with a person ahead walking towards the robot.
  PeriodData d = standing_period(cfg);
  d.x0x = AxisState(0.0, 0.4, 0.0);
  d.step_elapsed = 0.2;
  d.people.assign(slots, PredictedPerson{});
  PredictedPerson& p = d.people[0];
  p.active = true;
  p.position = Vec2(2.5, 0.1);
  p.velocity = Vec2(-0.5, 0.0);
  p.radius = cfg.robot.person_radius;
  p.normals.assign(N + 1, Vec2(-1.0, 0.0));
  d.people[1].normals.assign(N + 1, Vec2(-1.0, 0.0));
  const SolveClock now{1.0, 1.0 - d.step_elapsed};
  const auto& r = plan_solver.solve(d, N, now);
  ASSERT_EQ(r.info.status, safewalk::solver::Status::Solved);
  plan_solver.remember(r, now);
  const Eigen::VectorXd plan_x = r.x;
  std::map<std::tuple<int, int, int>, Bound> plan_rows;  // (kind, sample, slot) -> state
  for (std::size_t l = 0; l < plan_solver.builder().tags().size(); ++l)
    for (std::size_t k = 0; k < plan_solver.builder().tags()[l].size(); ++k) {
      const RowTag& t = plan_solver.builder().tags()[l][k];
      plan_rows[{static_cast<int>(t.kind), t.sample, t.slot}] = r.active_set.rows[l][k];
    }

  // The continuation's period: the state of the plan's sample 1, a stop.
  const Prediction& P = plan_solver.builder().prediction();
  const auto state_at = [&](const AxisState& x0, const Eigen::VectorXd& x, int axis, int i) {
    const Eigen::VectorXd u = unit * x.segment(axis * N, N);
    return AxisState(P.F_pos.row(i).dot(x0) + P.G_pos.row(i).dot(u), P.F_vel.row(i).dot(x0) + P.G_vel.row(i).dot(u),
                     P.F_acc.row(i).dot(x0) + P.G_acc.row(i).dot(u));
  };
  PeriodData c = d;
  c.x0x = state_at(d.x0x, plan_x, 0, 1);
  c.x0y = state_at(d.x0y, plan_x, 1, 1);
  c.step_elapsed = d.step_elapsed + tau;
  c.stopping = true;
  for (auto& v : c.velocity_ref) v.setZero();
  const SolveClock later{now.stamp + tau, now.step_start};
  stop_solver.solve_from(plan_solver, c, N, later);
  ASSERT_EQ(stop_solver.warm_guess(), WarmGuess::Borrowed);
  const Eigen::VectorXd& g = stop_solver.warm_x();
  for (int i = 1; i < N; ++i)
    for (int axis = 0; axis < 2; ++axis)
      EXPECT_NEAR(state_at(axis == 0 ? c.x0x : c.x0y, g, axis, i)(0),
                  state_at(axis == 0 ? d.x0x : d.x0y, plan_x, axis, i + 1)(0), kSameTrajectory)
          << "sample " << i << " axis " << axis;
  int compared = 0;
  for (std::size_t l = 0; l < stop_solver.builder().tags().size(); ++l)
    for (std::size_t k = 0; k < stop_solver.builder().tags()[l].size(); ++k) {
      const RowTag& t = stop_solver.builder().tags()[l][k];
      if (t.sample == 0 || t.sample >= N) continue;
      const auto it = plan_rows.find({static_cast<int>(t.kind), t.sample + 1, t.slot});
      if (it == plan_rows.end()) continue;
      EXPECT_EQ(stop_solver.warm_set().rows[l][k], it->second)
          << to_string(t.kind) << " at sample " << t.sample << " slot " << t.slot;
      ++compared;
    }
  EXPECT_GT(compared, 10 * N);

  // Another layout: the solver's own memory (none yet: cold).
  HierarchySolver fresh(cfg, Hierarchy::PassiveSafety, slots, ShiftedGuess::Completed);
  PeriodData wide = d;
  wide.people.resize(slots + 3, d.people[1]);
  other_layout.remember(other_layout.solve(wide, N, now), now);
  ASSERT_TRUE(other_layout.has_memory());
  fresh.solve_from(other_layout, c, N, later);
  EXPECT_EQ(fresh.warm_guess(), WarmGuess::Cold);
}

// solve_from keeps the better of two guesses, the source's and the
// solver's own memory: the one whose x violates the new problem's first
// level less in least squares. A memory of wild jerks loses to a real one.
TEST(WarmStart, ASolveFromAnotherMemoryKeepsTheGuessThatViolatesTheFirstLevelLess) {
  const PlannerConfig cfg = default_config();
  const int N = cfg.mpc.horizon_samples;
  constexpr double kWild = 1e3;  // scaled jerks: far outside anything walkable
  PeriodData d = standing_period(cfg);
  const SolveClock now{1.0, 1.0};
  const SolveClock later{1.0 + cfg.mpc.tau, 1.0};
  for (const bool source_is_wild : {true, false}) {
    HierarchySolver source(cfg, Hierarchy::PassiveSafety, 0);
    HierarchySolver own(cfg, Hierarchy::PassiveSafety, 0, ShiftedGuess::Completed);
    const auto& real = source.solve(d, N, now);
    ASSERT_EQ(real.info.status, safewalk::solver::Status::Solved);
    safewalk::solver::Result good = real;
    own.solve(d, N, now);  // builds its rows
    safewalk::solver::Result wild = synthetic_result(own.builder());
    wild.x.head(2 * N).setConstant(kWild);
    source.remember(source_is_wild ? wild : good, now);
    own.remember(source_is_wild ? good : wild, now);
    own.solve_from(source, d, N, later);
    EXPECT_EQ(own.warm_guess(), source_is_wild ? WarmGuess::Shifted : WarmGuess::Borrowed)
        << (source_is_wild ? "wild source" : "wild own memory");
    EXPECT_LT(own.warm_x().head(2 * N).lpNorm<Eigen::Infinity>(), kWild);
  }
}

// solve_first_level_from: the problem's first level alone decides whether
// it can hold, as the whole solve does (its least-squares violation is
// unique and comes first), and leaves the guess of solve_from() prepared,
// so that solve_prepared() is the same solve as solve_from(). A stop from
// 0.4 m/s with a person walking at the robot: out of reach when it starts
// 0.7 m ahead at 1 m/s (the first level cannot hold), a stop well clear
// of it when it starts 6 m ahead at 0.5 m/s.
TEST(WarmStart, TheFirstLevelAloneHoldsExactlyWhenTheWholeSolvesFirstLevelDoes) {
  const PlannerConfig cfg = default_config();
  const int N = cfg.mpc.horizon_samples, slots = 1;
  constexpr double kHolds = 1e-6;          // m: the planner's tolerance on a hard row
  constexpr double kSameMinimum = 1e-6;    // relative: two least-squares minima of the same level
  const SolveClock now{1.0, 1.0 - 0.2};
  for (const bool reachable : {false, true}) {
    PeriodData d = standing_period(cfg);
    d.x0x = AxisState(0.0, 0.4, 0.0);
    d.step_elapsed = 0.2;
    d.stopping = true;
    for (auto& v : d.velocity_ref) v.setZero();
    d.people.assign(slots, PredictedPerson{});
    PredictedPerson& p = d.people[0];
    p.active = true;
    p.position = reachable ? Vec2(6.0, 0.0) : Vec2(0.7 + cfg.robot.person_radius, 0.0);
    p.velocity = reachable ? Vec2(-0.5, 0.0) : Vec2(-1.0, 0.0);
    p.radius = cfg.robot.person_radius;
    p.normals.assign(N + 1, Vec2(-1.0, 0.0));
    HierarchySolver alone(cfg, Hierarchy::PassiveSafety, slots, ShiftedGuess::Completed);
    HierarchySolver whole(cfg, Hierarchy::PassiveSafety, slots, ShiftedGuess::Completed);
    const safewalk::solver::Result first = alone.solve_first_level_from(alone, d, N, now);
    ASSERT_EQ(first.info.status, safewalk::solver::Status::Solved);
    ASSERT_EQ(first.active_set.rows.size(), 1u);  // one level
    const safewalk::solver::Result prepared = alone.solve_prepared();
    PeriodData e = d;
    const safewalk::solver::Result& direct = whole.solve_from(whole, e, N, now);
    ASSERT_EQ(direct.info.status, safewalk::solver::Status::Solved);
    EXPECT_EQ(prepared.x, direct.x);
    EXPECT_EQ(prepared.active_set.rows, direct.active_set.rows);
    // The first level's squared violation, rows and simple bounds, at x.
    const safewalk::solver::Level& L = whole.builder().problem().levels[0];
    const auto squared_violation = [&](const Eigen::VectorXd& x) {
      const Eigen::VectorXd ax = L.A * x;
      double sum = 0.0;
      for (int k = 0; k < ax.size(); ++k) {
        const double v = std::max({0.0, L.lb(k) - ax(k), ax(k) - L.ub(k)});
        sum += v * v;
      }
      for (int j = 0; j < L.x_lb.size(); ++j) {
        const double v = std::max({0.0, L.x_lb(j) - x(j), x(j) - L.x_ub(j)});
        sum += v * v;
      }
      return sum;
    };
    const double v_first = whole.builder().level_violation(first.x, 0);
    const double v_whole = whole.builder().level_violation(direct.x, 0);
    EXPECT_EQ(v_first > kHolds, v_whole > kHolds) << v_first << " " << v_whole;
    EXPECT_EQ(v_whole > kHolds, !reachable) << v_whole;
    const double s_first = squared_violation(first.x), s_whole = squared_violation(direct.x);
    EXPECT_NEAR(s_first, s_whole, kSameMinimum * std::max(1.0, s_whole)) << (reachable ? "reachable" : "unreachable");
  }
}
