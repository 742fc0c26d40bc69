// Certification of degenerate many-level optima (the cone test of
// server/solver/src/cone_test.cpp): hierarchies built like the hierarchy of
// time, a first level of inequalities with many rows at a bound at its
// optimum (positive combinations of each other, scaled copies: more rows at
// a bound than the multipliers need), then levels whose rows demand more
// than the first level allows (each one violated, its gradient balanced by
// a cone of the first level's rows, not by a unique basis), then an
// objective. From the problem's own answer (exact) and from it with rows
// changed (nearly exact), the answer is CascadeSolver's on every level's
// violation norm and satisfies the optimality conditions recomputed from
// the data (a nonnegative least squares for the multipliers, independent of
// the solver); most exact guesses are certified in one pass, with no
// cascade iteration and no active-set change.
#include "safewalk/solver/lexls.hpp"
#include "support/random_problems.hpp"
#include "support/same_optimum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace sw = safewalk::solver;

namespace {

constexpr unsigned kSeeds = 40;          // problems drawn
constexpr int kMinVariables = 6;         // n uniform in [kMinVariables, kMaxVariables]
constexpr int kMaxVariables = 24;
constexpr int kDemandLevels = 12;        // levels between the first one and the objective
constexpr double kNormTolerance = 1e-9;  // per level, relative to the problem's scale
constexpr double kKktTolerance = 1e-6;   // the independent KKT check's residual
constexpr int kFlips = 2;                // rows changed in a nearly exact guess

// The degenerate hierarchy of one seed (see the file's comment).
sw::Problem degenerate_hierarchy(unsigned seed) {
  std::mt19937 rng(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = pick(kMinVariables, kMaxVariables);
  sw::Problem pb;
  pb.num_variables = n;
  Eigen::VectorXd xs(n);  // a point where the first level's tight rows meet
  for (int j = 0; j < n; ++j) xs[j] = gauss(rng);
  // the first level: n / 2 base rows tight at xs, rows that are positive
  // combinations or scaled copies of them (also tight at xs), and loose rows
  const int base = std::max(2, n / 2);
  const int combos = 2 * base, loose = n;
  std::vector<Eigen::VectorXd> tight;
  for (int i = 0; i < base; ++i) {
    Eigen::VectorXd a(n);
    for (int j = 0; j < n; ++j) a[j] = gauss(rng);
    tight.push_back(a);
  }
  for (int i = 0; i < combos; ++i) {
    Eigen::VectorXd a = uni(0.5, 2.0) * tight[pick(0, base - 1)];
    if (pick(0, 1) == 0) a += uni(0.1, 1.0) * tight[pick(0, base - 1)];
    tight.push_back(a);
  }
  sw::Level L0;
  const int m0 = static_cast<int>(tight.size()) + loose;
  L0.A.resize(m0, n);
  L0.lb.resize(m0);
  L0.ub.resize(m0);
  for (int i = 0; i < m0; ++i) {
    const bool is_tight = i < static_cast<int>(tight.size());
    Eigen::VectorXd a(n);
    if (is_tight) {
      a = tight[i];
    } else {
      for (int j = 0; j < n; ++j) a[j] = gauss(rng);
    }
    L0.A.row(i) = a.transpose();
    L0.ub[i] = a.dot(xs) + (is_tight ? 0.0 : uni(0.5, 3.0));
    L0.lb[i] = -sw::kInfinity;
  }
  pb.levels.push_back(L0);
  // the demands: c = a positive combination of tight rows plus a free part,
  // c x >= c xs + t, which the first level does not allow
  for (int k = 0; k < kDemandLevels; ++k) {
    sw::Level L;
    const int m = pick(1, 2);
    L.A.resize(m, n);
    L.lb.resize(m);
    L.ub.resize(m);
    for (int i = 0; i < m; ++i) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
      const int terms = pick(2, 4);
      for (int t = 0; t < terms; ++t) c += uni(0.2, 1.0) * tight[pick(0, static_cast<int>(tight.size()) - 1)];
      for (int j = 0; j < n; ++j) c[j] += 0.3 * gauss(rng);
      L.A.row(i) = c.transpose();
      L.lb[i] = c.dot(xs) + uni(0.2, 2.0);
      L.ub[i] = sw::kInfinity;
    }
    pb.levels.push_back(L);
  }
  // the objective: x near a random target
  sw::Level obj;
  obj.A = Eigen::MatrixXd::Identity(n, n);
  obj.lb.resize(n);
  for (int j = 0; j < n; ++j) obj.lb[j] = xs[j] + gauss(rng);
  obj.ub = obj.lb;
  pb.levels.push_back(obj);
  return pb;
}

void expect_same_optimum(const sw::Problem& pb, const sw::Result& ref, const sw::Result& r, const std::string& what) {
  sw::testing::expect_same_optimum(pb, ref, r, what, kNormTolerance, kKktTolerance);
  EXPECT_LE(r.info.kkt_residual, kKktTolerance) << what;
}

}  // namespace

TEST(solver_cone_test, DegenerateHierarchiesFromExactAndNearlyExactGuesses) {
  int problems = 0, certified = 0, degenerate = 0;
  std::mt19937 flip_rng(7);
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const sw::Problem pb = degenerate_hierarchy(seed);
    const std::string id = "seed " + std::to_string(seed) + " (n = " + std::to_string(pb.num_variables) + ")";
    sw::CascadeSolver reference;
    const sw::Result ref = reference.solve(pb);
    ASSERT_EQ(ref.info.status, sw::Status::Solved) << id;
    sw::LexLsSolver cold_solver, solver;
    const sw::Result cold = cold_solver.solve(pb);
    expect_same_optimum(pb, ref, cold, id + " cold");
    ++problems;
    // degenerate: more first-level rows at their bound than n
    int at_bound = 0;
    for (const sw::Bound b : cold.active_set.rows[0]) at_bound += b != sw::Bound::Inactive;
    const Eigen::VectorXd a0 = pb.levels[0].A * cold.x;
    int tight = 0;
    for (int i = 0; i < a0.size(); ++i) tight += std::abs(a0[i] - pb.levels[0].ub[i]) <= 1e-9 * (1.0 + std::abs(a0[i]));
    degenerate += tight > at_bound;
    const sw::Result exact = solver.solve(pb, {&cold.active_set, &cold.x});
    expect_same_optimum(pb, ref, exact, id + " exact");
    const int levels = static_cast<int>(pb.levels.size());
    if (exact.info.certified_levels == levels && exact.info.level_iterations == 0) {
      EXPECT_EQ(exact.info.active_set_changes, 0) << id;
      EXPECT_EQ(exact.info.iterations, 1) << id;
      ++certified;
    }
    const sw::ActiveSet near = sw::testing::flip_rows(pb, cold.active_set, kFlips, flip_rng);
    const sw::Result nearly = solver.solve(pb, {&near, &cold.x});
    expect_same_optimum(pb, ref, nearly, id + " nearly exact");
  }
  std::printf("degenerate hierarchies certified from their own answer: %d of %d (%d with more rows at the first "
              "level's bound than its final working set)\n",
              certified, problems, degenerate);
  EXPECT_GE(certified * 10, problems * 8) << certified << " of " << problems << " exact guesses certified";
  EXPECT_GE(degenerate * 2, problems) << "the problems are not degenerate";
}
