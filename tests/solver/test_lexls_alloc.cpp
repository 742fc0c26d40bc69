// Once set up for a problem size, solve() does not touch the heap: neither
// operator new nor malloc (Eigen's temporaries), counted by
// support/heap_counter.hpp.
#include "heap_counter.hpp"
#include "safewalk/solver/lexls.hpp"
#include "support/random_problems.hpp"
#include "support/walking_mpc.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <functional>
#include <vector>

namespace sw = safewalk::solver;

namespace {

long count_during(const std::function<void()>& f) { return safewalk::test::heap_allocations_during(f); }

}  // namespace

TEST(solver_alloc, CountingAllocatorSeesAllocations) {
  // The instrument works: a vector's allocation, and an Eigen matrix's
  // (Eigen calls malloc, not operator new).
  EXPECT_GE(count_during([] { std::vector<double> v(100); (void)v; }), 1);
  EXPECT_GE(count_during([] {
              Eigen::MatrixXd m = Eigen::MatrixXd::Identity(20, 20);
              Eigen::VectorXd y = -(m * Eigen::VectorXd::Ones(20));
              (void)y;
            }),
            1);
}

// Two levels, the 20 levels, and the 20 levels with the identification
// phase on every level (Settings::identification_levels: its weights, its
// set of every level, the repair's re-certification of it).
TEST(solver_alloc, WalkingMpcSolvesDoNotAllocate) {
  for (const int config : {0, 1, 2}) {
    const bool hot = config > 0;
    const char* what = config == 0 ? "two levels" : config == 1 ? "hierarchy" : "hierarchy, phase on every level";
    sw::testing::WalkingMpcOptions o;
    o.hierarchy_of_time = hot;
    sw::testing::WalkingMpc mpc(o);
    sw::Problem pb;
    sw::Settings settings;
    if (config == 2) settings.identification_levels = 64;
    sw::LexLsSolver solver(settings);
    Eigen::VectorXd x_guess;
    sw::ActiveSet as_guess;
    int phases = 0;
    for (int k = 0; k < 20; ++k) {
      mpc.build(pb);
      sw::WarmStart ws;
      if (k > 0) ws = {&as_guess, &x_guess};
      const long allocations = count_during([&] { solver.solve(pb, ws); });
      if (k > 0) {
        EXPECT_EQ(allocations, 0) << what << " period " << k;
        phases += solver.result().info.newton_factorizations > 0;
      }
      EXPECT_EQ(solver.result().info.status, sw::Status::Solved);
      mpc.shift(solver.result().x, solver.result().active_set, x_guess, as_guess);
      mpc.advance(solver.result().x);
    }
    if (config == 2) {
      EXPECT_GE(phases, 10) << what;  // the path under test was taken
    }
  }
}

TEST(solver_alloc, RandomProblemsDoNotAllocateOnceSized) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const sw::Problem pb = sw::testing::random_problem(seed);
    sw::Settings s;
    s.regularization = seed % 2 ? 1e-3 : 0.0;
    sw::LexLsSolver solver(s);
    solver.solve(pb);  // sizes the buffers
    const long allocations = count_during([&] { solver.solve(pb); });
    EXPECT_EQ(allocations, 0) << "seed " << seed;
  }
}

TEST(solver_alloc, ReserveSizesTheBuffers) {
  const sw::Problem pb = sw::testing::random_problem(11);
  sw::LexLsSolver solver;
  std::vector<int> rows;
  for (const sw::Level& L : pb.levels) rows.push_back(static_cast<int>(L.A.rows() + L.x_lb.size()));
  solver.reserve(pb.num_variables, rows);
  solver.solve(pb);  // result vectors are sized here
  EXPECT_EQ(count_during([&] { solver.solve(pb); }), 0);
}

// The identification phase's buffers are sized with the others: a solver
// whose first solve skipped the phase (a warm start whose probe finished)
// does not allocate when a later solve runs it.
TEST(solver_alloc, IdentificationPhaseDoesNotAllocateLater) {
  sw::testing::WalkingMpcOptions o;
  o.people = 0;
  sw::testing::WalkingMpc mpc(o);
  sw::Problem pb;
  mpc.build(pb);
  sw::LexLsSolver other;
  const sw::Result first = other.solve(pb);
  ASSERT_EQ(first.info.status, sw::Status::Solved);
  sw::LexLsSolver solver;
  solver.solve(pb, sw::WarmStart{&first.active_set, &first.x});  // the optimum itself: the probe finishes
  EXPECT_LE(solver.result().info.iterations, 2);
  const long allocations = count_during([&] { solver.solve(pb); });  // cold: the phase runs
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(solver.result().info.status, sw::Status::Solved);
}

// Certifying a guess (a warm start from the problem's own answer: one batch
// factorization per level, no cascade) does not allocate either: two levels,
// and the hierarchy of time, whose degenerate levels take the cone test and
// whose uncertified periods the repair.
TEST(solver_alloc, CertifiedGuessDoesNotAllocate) {
  for (const auto& [people, levels20] : {std::pair{0, false}, {4, false}, {4, true}}) {
    sw::testing::WalkingMpcOptions o;
    o.people = people;
    o.hierarchy_of_time = levels20;
    sw::testing::WalkingMpc mpc(o);
    sw::Problem pb;
    sw::LexLsSolver solver;
    int certified = 0;
    for (int k = 0; k < 20; ++k) {
      mpc.build(pb);
      const sw::Result cold = solver.solve(pb);
      ASSERT_EQ(cold.info.status, sw::Status::Solved);
      const long allocations = count_during([&] { solver.solve(pb, sw::WarmStart{&cold.active_set, &cold.x}); });
      EXPECT_EQ(allocations, 0) << (o.hierarchy_of_time ? "20 levels, " : "") << o.people << " people, period " << k;
      certified += solver.result().info.iterations == 1 && solver.result().info.active_set_changes == 0;
      mpc.advance(cold.x);
    }
    EXPECT_GE(certified, o.hierarchy_of_time ? 8 : 15)
        << (o.hierarchy_of_time ? "20 levels, " : "") << o.people << " people";  // the path under test was taken
  }
}
