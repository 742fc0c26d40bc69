// The Safe SQP period does not allocate: once the problem sizes have been
// seen, a period of table 8.9's configuration (N_s dtau = 80 ms, 30
// degrees, tau in [0.05, 0.15] s), walking alone or among people, touches no
// heap, as the fixed-timing period (test_alloc.cpp).
//
// Counted (support/heap_counter.hpp): operator new, and malloc, calloc and
// realloc called from the statically linked code (the planner, the solver,
// Eigen's matrices).
#include "closed_loop.hpp"
#include "heap_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <vector>

using safewalk::test::heap_allocations_during;

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

// Table 8.9's boxes (as safewalk-bench-planner's Safe SQP families).
PlannerConfig table_8_9() {
  PlannerConfig cfg = config_for(Strategy::Mitigation);
  cfg.mpc.step_duration_interval = 0.08;
  cfg.mpc.step_rotation_interval = 30.0;
  cfg.mpc.tau_min = 0.05;
  cfg.mpc.tau_max = 0.15;
  return cfg;
}

struct Counted {
  long worst = 0;
  int walking = 0;
  int varied_tau = 0;  // plans whose tau is not the previous plan's
  int people_rows = 0;  // plans made with someone in view
};

// Plans `periods` periods after `warmup` ones, people (if any) walking at
// their velocities; the worst count of allocations of one period.
Counted count(const PlannerConfig& cfg, std::vector<Person> people, int warmup, int periods) {
  Planner planner(cfg);
  planner.set_goal(velocity_goal(0.3));
  RobotState s = standing_state();
  CrowdObservation crowd;
  Counted c;
  double last_tau = 0.0;
  for (int k = 0; k < warmup + periods; ++k) {
    if (!people.empty()) {
      ++crowd.seq;
      crowd.stamp = s.stamp;
      crowd.people = people;
      planner.set_crowd(crowd);
    }
    const bool counted = k >= warmup;
    const Plan* p_ptr = nullptr;
    const long allocations = heap_allocations_during([&] { p_ptr = &planner.plan(s); });
    const Plan& p = *p_ptr;
    if (counted) {
      c.worst = std::max(c.worst, allocations);
      c.walking += p.status == PlanStatus::Walking;
      c.varied_tau += p.tau != last_tau;
      c.people_rows += !people.empty();
    }
    last_tau = p.tau;
    advance(s, p, cfg);
    for (Person& q : people) q.position += p.tau * q.velocity;
  }
  return c;
}

}  // namespace

// The counter sees operator new and Eigen's malloc.
TEST(SqpAlloc, TheCounterSeesAllocations) {
  const auto counted = [](auto&& f) { return heap_allocations_during(f); };
  std::vector<double>* v = nullptr;
  EXPECT_GE(counted([&] { v = new std::vector<double>(64); }), 2);
  delete v;
  Eigen::MatrixXd m;
  EXPECT_GE(counted([&] { m = Eigen::MatrixXd::Zero(8, 8); }), 1);  // Eigen's own malloc
  EXPECT_EQ(m.rows(), 8);
}

TEST(SqpAlloc, WalkingAlonePeriodsDoNotAllocate) {
  const Counted c = count(table_8_9(), {}, 40, 80);
  EXPECT_EQ(c.walking, 80);
  EXPECT_GT(c.varied_tau, 40) << "tau* hardly changed: the period's tau-dependent work was not exercised";
  EXPECT_EQ(c.worst, 0) << "heap allocations in a Safe SQP period walking alone";
}

// Two people walk beside the robot's path, in view: their rows, the
// continuation among people.
TEST(SqpAlloc, PeriodsAmongPeopleDoNotAllocate) {
  const std::vector<Person> people = {Person{1, Vec2(1.0, 1.6), Vec2(0.3, 0.0), 0.5},
                                      Person{2, Vec2(2.0, -1.6), Vec2(0.3, 0.0), 0.5}};
  const Counted c = count(table_8_9(), people, 40, 60);
  EXPECT_EQ(c.walking, 60);
  EXPECT_EQ(c.worst, 0) << "heap allocations in a Safe SQP period among people";
}

// The periodic guess (sqp.warm_start two_steps: the problem two or four
// steps back, certified) and its fallback to the shifted guess, walking alone.
TEST(SqpAlloc, PeriodicGuessPeriodsDoNotAllocate) {
  PlannerConfig cfg = table_8_9();
  cfg.sqp.warm_start = SqpWarmStart::TwoSteps;
  const Counted c = count(cfg, {}, 60, 100);
  EXPECT_EQ(c.walking, 100);
  EXPECT_EQ(c.worst, 0) << "heap allocations in a Safe SQP period from the periodic guess";
}
