// The identification phase on problems of more than two levels
// (Settings::identification_levels): the phase only changes the path, so
// from every start the answer is the cascade's.
//
// - Random hierarchies (2 to 12 constraint levels, feasible and infeasible,
//   rank-deficient and duplicated rows within and across levels, empty
//   levels, simple bounds; then an objective of at least n equalities), cold,
//   from their own answer (exact), from it with two rows changed (nearly
//   exact) and from a random set at x = 0 (wrong): every level's violation
//   norm equal to CascadeSolver's to 1e-9 x scale, and the optimality
//   conditions recomputed from the data (kkt_check.hpp) to 1e-6. Where
//   CascadeSolver's own answer does not satisfy those conditions to 1e-9
//   (a few large-violation problems), the norms are compared with
//   LexLsSolver's cascade without the phase instead. The phase
//   ran (its Newton factorizations counted) on every cold solve, and its set
//   was the answer (certified in one pass, no cascade iteration) in at least
//   a share of the problems whose later constraint levels are feasible (the
//   weighted form's optimum is then the lexicographic one).
// - Two-level problems take the same arithmetic whatever
//   identification_levels: bit-identical answers and counters.
// - The 20-level walking MPC in closed loop from the shifted guess: the
//   same optimum as the cascade without the phase (violation norms to 1e-7 x
//   scale; the problems' jerk coefficients of 1e-4 make the last level's x
//   sensitive), KKT recomputed to 1e-6.
#include "safewalk/solver/lexls.hpp"
#include "support/kkt_check.hpp"
#include "support/random_problems.hpp"
#include "support/same_optimum.hpp"
#include "support/walking_mpc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

namespace sw = safewalk::solver;

namespace {

constexpr unsigned kSeeds = 160;          // seeded random hierarchies drawn
constexpr int kMinConstraintLevels = 2;   // fewer: a two-level problem (skipped here)
constexpr int kManyLevels = 64;           // Settings::identification_levels of the phase's solver
constexpr double kNormTolerance = 1e-9;   // per level, relative to the problem's scale
constexpr double kKktTolerance = 1e-6;    // the independent KKT check's residual
constexpr double kReferenceKkt = 1e-9;    // CascadeSolver's answer is the oracle when its KKT residual is below this
constexpr double kFeasibleLevel = 1e-12;  // a level's squared violation norm below this: feasible
constexpr int kFlips = 2;                 // rows changed in the nearly exact guess
// Share of the problems with feasible later constraint levels whose phase's
// set (cold) is the answer (31 of 34 of the seeds drawn) that the test asks for.
constexpr double kMinCertifiedShare = 0.75;
constexpr double kMpcNormTolerance = 1e-7;  // the walking MPC, per level, relative to its scale
constexpr int kMpcPeriods = 60;             // closed-loop periods of the walking MPC
constexpr int kMpcSkip = 5;                 // its start-up periods (robot at rest), not checked

sw::testing::RandomProblemOptions many_level_options() {
  sw::testing::RandomProblemOptions opt;
  opt.min_variables = 4;
  opt.max_variables = 24;
  opt.max_levels = 12;
  opt.max_rows_per_level = 10;
  return opt;
}

sw::Settings phase_settings() {
  sw::Settings s;
  s.identification_levels = kManyLevels;
  return s;
}

bool later_levels_feasible(const sw::Result& ref) {
  for (std::size_t k = 1; k + 1 < ref.squared_norm.size(); ++k)
    if (ref.squared_norm[k] > kFeasibleLevel) return false;
  return true;
}

bool has_constraint_rows(const sw::Problem& pb) {
  for (std::size_t k = 0; k + 1 < pb.levels.size(); ++k)
    if (pb.levels[k].A.rows() + pb.levels[k].x_lb.size() > 0) return true;
  return false;
}

bool certified_in_one_pass(const sw::Problem& pb, const sw::Result& r) {
  return r.info.certified_levels == static_cast<int>(pb.levels.size()) && r.info.level_iterations == 0;
}

}  // namespace

TEST(solver_identification_levels, RandomHierarchiesFromEveryStartAgreeWithTheCascade) {
  const auto opt = many_level_options();
  int problems = 0, feasible = 0, feasible_certified = 0, inaccurate_references = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const sw::Problem pb = sw::testing::random_many_level_problem(seed, opt);
    const int levels = static_cast<int>(pb.levels.size());
    if (levels < kMinConstraintLevels + 1 || !has_constraint_rows(pb)) continue;
    ++problems;
    const std::string id = "seed " + std::to_string(seed) + " (" + std::to_string(levels) + " levels)";
    sw::CascadeSolver reference;
    const sw::Result cascade = reference.solve(pb);
    ASSERT_EQ(cascade.info.status, sw::Status::Solved) << id;
    sw::Settings cascade_only;
    cascade_only.identification_weight = 0.0;
    const sw::Result alone = sw::LexLsSolver(cascade_only).solve(pb);
    const bool accurate = sw::testing::kkt_residual(pb, cascade.x) <= kReferenceKkt;
    inaccurate_references += !accurate;
    const sw::Result& ref = accurate ? cascade : alone;
    sw::LexLsSolver solver(phase_settings());

    const sw::Result cold = solver.solve(pb);
    sw::testing::expect_same_optimum(pb, ref, cold, "cold, " + id, kNormTolerance, kKktTolerance);
    EXPECT_GT(cold.info.newton_factorizations, 0) << "the phase did not run, " << id;
    if (later_levels_feasible(ref)) {
      ++feasible;
      feasible_certified += certified_in_one_pass(pb, cold);
    }

    const sw::Result exact = solver.solve(pb, {&cold.active_set, &cold.x});
    sw::testing::expect_same_optimum(pb, ref, exact, "exact, " + id, kNormTolerance, kKktTolerance);

    std::mt19937 rng(seed);
    const sw::ActiveSet near = sw::testing::flip_rows(pb, cold.active_set, kFlips, rng);
    sw::testing::expect_same_optimum(pb, ref, solver.solve(pb, {&near, &cold.x}), "nearly exact, " + id,
                                     kNormTolerance, kKktTolerance);

    sw::ActiveSet wrong = cold.active_set;
    for (auto& level : wrong.rows)
      for (sw::Bound& b : level) b = static_cast<sw::Bound>(std::uniform_int_distribution<int>(0, 2)(rng));
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(pb.num_variables);
    const sw::Result from_wrong = solver.solve(pb, {&wrong, &zero});
    sw::testing::expect_same_optimum(pb, ref, from_wrong, "wrong, " + id, kNormTolerance, kKktTolerance);
  }
  std::printf("%d hierarchies (CascadeSolver inaccurate on %d); later constraint levels feasible in %d, their phase's "
              "set certified in %d\n", problems, inaccurate_references, feasible, feasible_certified);
  EXPECT_GE(problems, 80);
  EXPECT_LE(inaccurate_references * 10, problems);
  EXPECT_GE(feasible, 20);
  EXPECT_GE(feasible_certified, kMinCertifiedShare * feasible)
      << feasible_certified << " of " << feasible << " phase's sets certified";
}

TEST(solver_identification_levels, TwoLevelProblemsTakeTheSamePathWhateverTheLevelLimit) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const sw::Problem pb = sw::testing::random_two_level_problem(seed);
    sw::LexLsSolver two, many(phase_settings());
    const sw::Result a = two.solve(pb);
    const sw::Result b = many.solve(pb);
    const std::string id = "seed " + std::to_string(seed);
    ASSERT_EQ(a.x.size(), b.x.size()) << id;
    for (int j = 0; j < a.x.size(); ++j) EXPECT_EQ(a.x[j], b.x[j]) << id << " x[" << j << "]";
    EXPECT_EQ(a.info.iterations, b.info.iterations) << id;
    EXPECT_EQ(a.info.active_set_changes, b.info.active_set_changes) << id;
    EXPECT_EQ(a.info.newton_factorizations, b.info.newton_factorizations) << id;
  }
}

TEST(solver_identification_levels, LevelLimitDecidesWhetherThePhaseRuns) {
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const sw::Problem pb = sw::testing::random_many_level_problem(seed, many_level_options());
    const int levels = static_cast<int>(pb.levels.size());
    if (levels < kMinConstraintLevels + 1 || !has_constraint_rows(pb)) continue;
    sw::Settings below, at;
    below.identification_levels = levels - 1;
    at.identification_levels = levels;
    const std::string id = "seed " + std::to_string(seed);
    EXPECT_EQ(sw::LexLsSolver(below).solve(pb).info.newton_factorizations, 0) << id;
    EXPECT_GT(sw::LexLsSolver(at).solve(pb).info.newton_factorizations, 0) << id;
  }
}

TEST(solver_identification_levels, HierarchyOfTimeFromTheShiftedGuess) {
  sw::testing::WalkingMpcOptions o;
  o.hierarchy_of_time = true;
  sw::testing::WalkingMpc mpc(o);
  sw::Settings cascade_only;
  cascade_only.identification_weight = 0.0;
  sw::LexLsSolver plain(cascade_only), phase(phase_settings());
  Eigen::VectorXd xg;
  sw::ActiveSet ag;
  int ran = 0;
  for (int k = 0; k < kMpcPeriods; ++k) {
    sw::Problem pb;
    mpc.build(pb);
    sw::WarmStart ws;
    if (k > 0) ws = {&ag, &xg};
    const sw::Result ref = plain.solve(pb, ws);
    if (k >= kMpcSkip) {
      const sw::Result r = phase.solve(pb, ws);
      const std::string id = "period " + std::to_string(k);
      sw::testing::expect_same_optimum(pb, ref, r, id, kMpcNormTolerance, kKktTolerance);
      ran += r.info.newton_factorizations > 0;
    }
    mpc.shift(ref.x, ref.active_set, xg, ag);
    mpc.advance(ref.x);
  }
  EXPECT_EQ(ran, kMpcPeriods - kMpcSkip);  // the shifted guess is never consistent: the phase runs every period
}
