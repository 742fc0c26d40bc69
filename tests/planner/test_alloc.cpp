// The control loop does not allocate: once the problem sizes have been seen,
// a period of steady walking (build + solve + plan) touches no heap: neither
// operator new nor malloc (support/heap_counter.hpp).
#include "closed_loop.hpp"
#include "heap_counter.hpp"
#include "warm_start.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <vector>

using safewalk::test::heap_allocations_during;
using namespace safewalk::planner;
using namespace safewalk::planner::test;

TEST(PlannerAlloc, TheCounterSeesAllocations) {
  std::vector<double>* v = nullptr;
  EXPECT_GE(heap_allocations_during([&] { v = new std::vector<double>(64); }), 2);
  delete v;
  Eigen::MatrixXd m;
  EXPECT_GE(heap_allocations_during([&] { m = Eigen::MatrixXd::Zero(8, 8); }), 1);  // Eigen's own malloc
  EXPECT_EQ(m.rows(), 8);
}

TEST(PlannerAlloc, SteadyWalkingPeriodsDoNotAllocate) {
  for (Strategy strategy : {Strategy::Mitigation, Strategy::EmergencyStop}) {
    PlannerConfig cfg = load_config(std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml");
    cfg.strategy = strategy;
    Planner planner(cfg);
    WalkGoal g;
    g.velocity = Vec2(0.3, 0.0);
    planner.set_goal(g);
    RobotState s = standing_state();
    for (int k = 0; k < 40; ++k) advance(s, planner.plan(s), cfg);  // warm-up: every phase seen
    long worst = 0;
    for (int k = 0; k < 80; ++k) {
      const Plan* p_ptr = nullptr;
      worst = std::max(worst, heap_allocations_during([&] { p_ptr = &planner.plan(s); }));
      const Plan& p = *p_ptr;
      ASSERT_EQ(p.status, PlanStatus::Walking);
      advance(s, p, cfg);
    }
    EXPECT_EQ(worst, 0) << to_string(strategy) << ": heap allocations in a control period";
  }
}

// Among people the period also solves the stopping continuation that keeps
// clear of them: that solve must not allocate either. Two people walk beside
// the robot's path, in view, so every plan walks and carries a continuation.
TEST(PlannerAlloc, PeriodsAmongPeopleWithTheirContinuationDoNotAllocate) {
  PlannerConfig cfg = load_config(std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml");
  cfg.strategy = Strategy::Mitigation;
  Planner planner(cfg);
  WalkGoal g;
  g.velocity = Vec2(0.3, 0.0);
  planner.set_goal(g);
  CrowdObservation crowd;
  crowd.people = {Person{1, Vec2(1.0, 1.6), Vec2(0.3, 0.0), 0.5}, Person{2, Vec2(2.0, -1.6), Vec2(0.3, 0.0), 0.5}};
  auto observe = [&](const RobotState& s) {
    CrowdObservation c = crowd;
    ++crowd.seq;
    c.seq = crowd.seq;
    c.stamp = s.stamp;
    for (auto& p : c.people) p.position += p.velocity * s.stamp;
    planner.set_crowd(c);
  };
  RobotState s = standing_state();
  for (int k = 0; k < 40; ++k) {
    observe(s);
    advance(s, planner.plan(s), cfg);
  }
  long worst = 0;
  int with_continuation = 0;
  for (int k = 0; k < 60; ++k) {
    observe(s);
    const Plan* p_ptr = nullptr;
    worst = std::max(worst, heap_allocations_during([&] { p_ptr = &planner.plan(s); }));
    const Plan& p = *p_ptr;
    ASSERT_EQ(p.status, PlanStatus::Walking) << p.message;
    if (!p.stop_samples.empty()) ++with_continuation;
    advance(s, p, cfg);
  }
  EXPECT_GT(with_continuation, 0) << "the people-aware continuation was never solved";
  EXPECT_EQ(worst, 0) << "heap allocations in a control period among people";
}

// The people-aware stop's first level alone (a plan that predicts a
// collision): once its sizes have been seen, building it, copying the first
// level into its own problem, solving it and then the whole problem from the
// same guess touch no heap. A stop from 0.4 m/s with a person walking at the
// robot from 0.7 m to 1.2 m away (the first level cannot hold at first).
TEST(PlannerAlloc, TheFirstLevelAloneAndTheWholeSolveAfterItDoNotAllocate) {
  const PlannerConfig cfg = default_config();
  const int N = cfg.mpc.horizon_samples, slots = 2;
  HierarchySolver hs(cfg, Hierarchy::PassiveSafety, slots, ShiftedGuess::Completed);
  PeriodData d;
  d.x0x = AxisState(0.0, 0.4, 0.0);
  d.x0y = AxisState(0.0, 0.0, 0.0);
  d.support = standing_state().support;
  d.step_elapsed = 0.2;
  d.stopping = true;
  d.velocity_ref.assign(N + 1, Vec2::Zero());
  d.obstacles.assign(N + 1, SampleHalfspace{});
  d.people.assign(slots, PredictedPerson{});
  for (auto& p : d.people) p.normals.assign(N + 1, Vec2(-1.0, 0.0));
  d.people[0].active = true;
  d.people[0].velocity = Vec2(-1.0, 0.0);
  d.people[0].radius = cfg.robot.person_radius;
  constexpr int kRounds = 6;
  long worst = 0;
  for (int k = 0; k < kRounds; ++k) {
    d.people[0].position = Vec2(0.7 + 0.1 * k + cfg.robot.person_radius, 0.0);
    const SolveClock now{1.0 + 0.1 * k, 0.8};
    const safewalk::solver::Result* first = nullptr;
    const safewalk::solver::Result* whole = nullptr;
    const long allocations = heap_allocations_during([&] {
      first = &hs.solve_first_level_from(hs, d, N, now);
      whole = &hs.solve_prepared();
    });
    ASSERT_EQ(first->info.status, safewalk::solver::Status::Solved) << k;
    ASSERT_EQ(whole->info.status, safewalk::solver::Status::Solved) << k;
    hs.remember(*whole, now);
    if (k > 0) worst = std::max(worst, allocations);  // the first round sizes the solvers
  }
  EXPECT_EQ(worst, 0) << "heap allocations in the first level's solve or the whole solve after it";
}
