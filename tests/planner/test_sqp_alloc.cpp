// The Safe SQP period does not allocate: once the problem sizes have been
// seen, a period of table 8.9's configuration (N_s dtau = 80 ms, 30
// degrees, tau in [0.05, 0.15] s), walking alone or among people, touches no
// heap, as the fixed-timing period (test_alloc.cpp).
//
// Counted: operator new, and malloc, calloc and realloc called from the
// statically linked code (the planner, Eigen's matrices: the binary links
// with -Wl,--wrap of the three). The solver's own work
// (solver::LexLsSolver::solve, wrapped too) is counted apart: its Eigen
// temporaries are the solver's (docs/safe_sqp.md, "Cost").
//
// SAFEWALK_ALLOC_TRACE=1 prints the call stack of every allocation counted
// (to find the one a failure reports).
#include "closed_loop.hpp"
#include "safewalk/solver/lexls.hpp"

#include <gtest/gtest.h>

#include <execinfo.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<long> g_solver_allocations{0};  // inside LexLsSolver::solve
std::atomic<bool> g_counting{false};
bool g_in_solver = false;
bool g_trace = false;
constexpr int kTraceDepth = 24;  // frames printed per allocation with SAFEWALK_ALLOC_TRACE

[[gnu::noinline]] void trace_allocation();

void count_allocation() {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  if (g_in_solver) {
    g_solver_allocations.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (g_trace) trace_allocation();
}

void trace_allocation() {
  g_counting = false;
  void* frames[kTraceDepth];
  const int depth = backtrace(frames, kTraceDepth);
  backtrace_symbols_fd(frames, depth, STDERR_FILENO);
  (void)!write(STDERR_FILENO, "--\n", 3);
  g_counting = true;
}
}  // namespace

extern "C" {
void* __real_malloc(std::size_t n);
void* __real_calloc(std::size_t count, std::size_t n);
void* __real_realloc(void* p, std::size_t n);
void* __wrap_malloc(std::size_t n) {
  count_allocation();
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t count, std::size_t n) {
  count_allocation();
  return __real_calloc(count, n);
}
void* __wrap_realloc(void* p, std::size_t n) {
  count_allocation();
  return __real_realloc(p, n);
}
// safewalk::solver::LexLsSolver::solve(const Problem&, const WarmStart&), called by the planner.
const safewalk::solver::Result& __real__ZN8safewalk6solver11LexLsSolver5solveERKNS0_7ProblemERKNS0_9WarmStartE(
    safewalk::solver::LexLsSolver* self, const safewalk::solver::Problem& problem,
    const safewalk::solver::WarmStart& warm_start);
const safewalk::solver::Result& __wrap__ZN8safewalk6solver11LexLsSolver5solveERKNS0_7ProblemERKNS0_9WarmStartE(
    safewalk::solver::LexLsSolver* self, const safewalk::solver::Problem& problem,
    const safewalk::solver::WarmStart& warm_start) {
  g_in_solver = true;
  const safewalk::solver::Result& r =
      __real__ZN8safewalk6solver11LexLsSolver5solveERKNS0_7ProblemERKNS0_9WarmStartE(self, problem, warm_start);
  g_in_solver = false;
  return r;
}
}

void* operator new(std::size_t n) {
  count_allocation();
  if (void* p = __real_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// operator new takes its memory from __real_malloc, which GCC does not know
// as malloc: freeing it with free is right, not a mismatch.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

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
  long worst = 0;         // outside the solver
  long solver_worst = 0;  // inside LexLsSolver::solve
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
    g_allocations = 0;
    g_solver_allocations = 0;
    g_counting = counted;
    const Plan& p = planner.plan(s);
    g_counting = false;
    if (counted) {
      c.worst = std::max(c.worst, g_allocations.load());
      c.solver_worst = std::max(c.solver_worst, g_solver_allocations.load());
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
  const auto counted = [](auto&& f) {
    g_allocations = 0;
    g_counting = true;
    f();
    g_counting = false;
    return g_allocations.load();
  };
  std::vector<double>* v = nullptr;
  EXPECT_GE(counted([&] { v = new std::vector<double>(64); }), 2);
  delete v;
  Eigen::MatrixXd m;
  EXPECT_GE(counted([&] { m = Eigen::MatrixXd::Zero(8, 8); }), 1);  // Eigen's own malloc
  EXPECT_EQ(m.rows(), 8);
}

TEST(SqpAlloc, WalkingAlonePeriodsDoNotAllocate) {
  g_trace = std::getenv("SAFEWALK_ALLOC_TRACE") != nullptr;
  const Counted c = count(table_8_9(), {}, 40, 80);
  EXPECT_EQ(c.walking, 80);
  EXPECT_GT(c.varied_tau, 40) << "tau* hardly changed: the period's tau-dependent work was not exercised";
  EXPECT_EQ(c.worst, 0) << "heap allocations in a Safe SQP period walking alone";
  std::printf("walking alone: at most %ld allocations a period inside the solver\n", c.solver_worst);
}

// Two people walk beside the robot's path, in view: their rows, the
// continuation among people.
TEST(SqpAlloc, PeriodsAmongPeopleDoNotAllocate) {
  g_trace = std::getenv("SAFEWALK_ALLOC_TRACE") != nullptr;
  const std::vector<Person> people = {Person{1, Vec2(1.0, 1.6), Vec2(0.3, 0.0), 0.5},
                                      Person{2, Vec2(2.0, -1.6), Vec2(0.3, 0.0), 0.5}};
  const Counted c = count(table_8_9(), people, 40, 60);
  EXPECT_EQ(c.walking, 60);
  EXPECT_EQ(c.worst, 0) << "heap allocations in a Safe SQP period among people";
  std::printf("among people: at most %ld allocations a period inside the solver\n", c.solver_worst);
}
