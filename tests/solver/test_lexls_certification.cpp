// Certification of candidate active sets on problems of many levels (10 to
// 30, as the hierarchy of time): from the problem's own answer (exact), from
// it with one to three rows changed (nearly exact) and from a random set at
// x = 0 (wrong), the answer is CascadeSolver's (every level's violation norm)
// and satisfies the optimality conditions recomputed from the data; an exact
// guess that is certified costs no iteration of the cascade (Info's
// certified_levels and level_iterations).
#include "safewalk/solver/lexls.hpp"
#include "support/random_problems.hpp"
#include "support/same_optimum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace sw = safewalk::solver;

namespace {

constexpr int kMinLevels = 10;            // the many-level problems of this test: 10 ..
constexpr int kMaxLevels = 30;            // .. 30 levels
constexpr unsigned kSeeds = 90;           // seeded problems drawn (those of fewer than kMinLevels levels are skipped)
constexpr double kNormTolerance = 1e-9;   // per level, relative to the problem's scale
constexpr double kKktTolerance = 1e-6;    // the independent KKT check's residual

sw::testing::RandomProblemOptions many_level_options() {
  sw::testing::RandomProblemOptions opt;
  opt.min_variables = 6;
  opt.max_variables = 30;
  opt.max_levels = kMaxLevels;
  opt.max_rows_per_level = 8;
  return opt;
}

void expect_same_optimum(const sw::Problem& pb, const sw::Result& ref, const sw::Result& r, const std::string& what) {
  sw::testing::expect_same_optimum(pb, ref, r, what, kNormTolerance, kKktTolerance);
}

}  // namespace

TEST(solver_certification, ManyLevelGuessesExactNearlyExactAndWrong) {
  const auto opt = many_level_options();
  int problems = 0, certified = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const sw::Problem pb = sw::testing::random_problem(seed, opt);
    const int levels = static_cast<int>(pb.levels.size());
    if (levels < kMinLevels || pb.num_variables == 0) continue;
    ++problems;
    const std::string id = "seed " + std::to_string(seed) + " (" + std::to_string(levels) + " levels)";
    sw::CascadeSolver reference;
    const sw::Result ref = reference.solve(pb);
    ASSERT_EQ(ref.info.status, sw::Status::Solved) << id;
    sw::LexLsSolver solver;
    const sw::Result first = solver.solve(pb);
    expect_same_optimum(pb, ref, first, "cold, " + id);
    EXPECT_EQ(first.info.certified_levels, 0) << id;

    const sw::Result exact = solver.solve(pb, {&first.active_set, &first.x});
    expect_same_optimum(pb, ref, exact, "exact, " + id);
    if (exact.info.certified_levels == levels) {
      // the certification path: one pass, nothing left to the cascade
      ++certified;
      EXPECT_EQ(exact.info.level_iterations, 0) << id;
      EXPECT_EQ(exact.info.active_set_changes, 0) << id;
      EXPECT_EQ(exact.info.iterations, 1) << id;
    } else {
      EXPECT_GT(exact.info.level_iterations, 0) << id;  // the cascade repaired it
    }

    std::mt19937 rng(seed);
    for (int flips = 1; flips <= 3; ++flips) {
      const sw::ActiveSet near = sw::testing::flip_rows(pb, first.active_set, flips, rng);
      const sw::Result nearly = solver.solve(pb, {&near, &first.x});
      expect_same_optimum(pb, ref, nearly, std::to_string(flips) + " rows wrong, " + id);
    }

    sw::ActiveSet wrong = first.active_set;
    for (auto& level : wrong.rows)
      for (sw::Bound& b : level) b = static_cast<sw::Bound>(std::uniform_int_distribution<int>(0, 2)(rng));
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(pb.num_variables);
    expect_same_optimum(pb, ref, solver.solve(pb, {&wrong, &zero}), "wrong, " + id);
  }
  EXPECT_GE(problems, 40);
  std::printf("exact guesses certified: %d of %d\n", certified, problems);
  EXPECT_GE(certified * 10, problems * 8) << certified << " of " << problems << " exact guesses certified";
}
