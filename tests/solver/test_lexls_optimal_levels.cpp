// Certified answers are optimal level by level: every level's objective
// (||v_k||^2 plus its simple bounds' violations, recomputed from the data
// and x) is compared with a cold CascadeSolver's, lexicographically: the
// first level where the two differ by more than the tolerance must not be
// one where the answer is above the reference (an answer accepted above its
// level's optimum). Problems:
//   - the walking MPC in closed loop (the benchmark's families: one
//     constraint level, the hierarchy of time, nobody near), from the
//     shifted guess and from the problem's own answer;
//   - random degenerate hierarchies whose collision-like levels ask for
//     little (violations of 1e-7 .. 1e-5 at the optimum: gradients far below
//     1, where an acceptance with an absolute floor passes nearly any
//     multipliers), from nearly exact guesses.
#include "safewalk/solver/lexls.hpp"
#include "support/degenerate_hierarchy.hpp"
#include "support/random_problems.hpp"
#include "support/walking_mpc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace sw = safewalk::solver;

namespace {

constexpr double kRelative = 1e-9;   // a level's objective may exceed the reference's by this fraction
constexpr double kAbsolute = 1e-16;  // plus this, times the problem's scale squared (round-off of ~0 levels)
constexpr int kPeriods = 60;         // closed-loop periods (as the benchmark)
constexpr int kSkip = 5;             // start-up transient not compared
constexpr unsigned kSeeds = 200;      // degenerate hierarchies drawn
constexpr double kMinDemand = 1e-7;  // their demands beyond what the first level allows
constexpr double kMaxDemand = 1e-5;
constexpr int kFlips = 4;            // rows changed in a nearly exact guess

// ||A x - clamp(A x, lb, ub)||^2 + ||x - clamp(x, x_lb, x_ub)||^2 per level.
std::vector<double> level_objectives(const sw::Problem& pb, const Eigen::VectorXd& x) {
  std::vector<double> f;
  for (const sw::Level& L : pb.levels) {
    double s = 0.0;
    const Eigen::VectorXd ax = L.A * x;
    for (int r = 0; r < ax.size(); ++r) {
      const double v = ax[r] - std::clamp(ax[r], L.lb[r], L.ub[r]);
      s += v * v;
    }
    for (int j = 0; j < L.x_lb.size(); ++j) {
      const double v = x[j] - std::clamp(x[j], L.x_lb[j], L.x_ub[j]);
      s += v * v;
    }
    f.push_back(s);
  }
  return f;
}

// The comparison of one answer with the reference.
struct Comparison {
  int level = -1;       // first level apart, -1 when none
  bool above = false;   // the answer's objective is above the reference's there
  double excess = 0.0;  // (f - f_ref) / (f_ref + floor) there
};

Comparison compare(const std::vector<double>& f, const std::vector<double>& ref, double scale) {
  const double floor = kAbsolute * scale * scale;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double d = f[k] - ref[k];
    if (std::abs(d) <= kRelative * ref[k] + floor) continue;
    return {static_cast<int>(k), d > 0.0, d / (ref[k] + floor)};
  }
  return {};
}

// Counts of a family's comparisons.
struct Tally {
  int answers = 0, above = 0, below = 0;
  double worst = 0.0;  // largest excess of an answer above the reference
  void add(const Comparison& c) {
    ++answers;
    if (c.level < 0) return;
    if (c.above) {
      ++above;
      worst = std::max(worst, c.excess);
    } else {
      ++below;
    }
  }
};

// The reference objectives: the lexicographically smaller of two cold
// cascades that finish (CascadeSolver, and LexLsSolver without the
// identification phase: the active-set cascade alone); empty when neither does.
std::vector<double> reference(const sw::Problem& pb, double scale) {
  sw::CascadeSolver cascade;
  sw::Settings alone;
  alone.identification_weight = 0.0;
  sw::LexLsSolver lexls(alone);
  std::vector<double> best;
  for (const sw::Result* r : {&cascade.solve(pb), &lexls.solve(pb)}) {
    if (r->info.status != sw::Status::Solved) continue;
    const std::vector<double> f = level_objectives(pb, r->x);
    if (!best.empty()) {
      const Comparison c = compare(f, best, scale);
      std::printf("references apart at level %d by %.3g\n", c.level, c.excess);
    }
    if (best.empty() || (compare(f, best, scale).level >= 0 && !compare(f, best, scale).above)) best = f;
  }
  return best;
}

struct Period {
  sw::Problem problem;
  Eigen::VectorXd x_guess, x_final;
  sw::ActiveSet as_guess, as_final;
};

// The benchmark's closed loop: each period's problem, its shifted guess and
// its own answer.
std::vector<Period> closed_loop(bool hierarchy_of_time, int people) {
  sw::testing::WalkingMpcOptions o;
  o.hierarchy_of_time = hierarchy_of_time;
  o.people = people;
  sw::testing::WalkingMpc mpc(o);
  sw::LexLsSolver solver;
  std::vector<Period> out;
  Eigen::VectorXd xg;
  sw::ActiveSet ag;
  for (int k = 0; k < kPeriods; ++k) {
    Period p;
    mpc.build(p.problem);
    sw::WarmStart ws;
    if (k > 0) ws = {&ag, &xg};
    const sw::Result& r = solver.solve(p.problem, ws);
    p.x_guess = xg;
    p.as_guess = ag;
    p.x_final = r.x;
    p.as_final = r.active_set;
    if (k >= kSkip) out.push_back(p);
    mpc.shift(r.x, r.active_set, xg, ag);
    mpc.advance(r.x);
  }
  return out;
}

void check_family(const char* name, bool hierarchy_of_time, int people) {
  const std::vector<Period> periods = closed_loop(hierarchy_of_time, people);
  Tally shifted, exact;
  sw::LexLsSolver solver;
  for (std::size_t i = 0; i < periods.size(); ++i) {
    const Period& p = periods[i];
    const double scale = sw::testing::problem_scale(p.problem);
    const std::vector<double> f_ref = reference(p.problem, scale);
    ASSERT_FALSE(f_ref.empty()) << name << " period " << i << ": no reference solved";
    const sw::Result& rs = solver.solve(p.problem, {&p.as_guess, &p.x_guess});
    const Comparison cs = compare(level_objectives(p.problem, rs.x), f_ref, scale);
    EXPECT_FALSE(cs.above) << name << " period " << i << " shifted: level " << cs.level << " above the optimum by "
                           << cs.excess << " (relative), certified " << rs.info.certified_levels << " levels, "
                           << rs.info.level_iterations << " level iterations";
    shifted.add(cs);
    const sw::Result& re = solver.solve(p.problem, {&p.as_final, &p.x_final});
    const Comparison ce = compare(level_objectives(p.problem, re.x), f_ref, scale);
    EXPECT_FALSE(ce.above) << name << " period " << i << " exact: level " << ce.level << " above the optimum by "
                           << ce.excess << " (relative), certified " << re.info.certified_levels << " levels, "
                           << re.info.level_iterations << " level iterations";
    exact.add(ce);
  }
  std::printf("%s: shifted %d answers, %d above the cascade (worst %.3g), %d below; exact %d, %d above (worst %.3g), "
              "%d below\n",
              name, shifted.answers, shifted.above, shifted.worst, shifted.below, exact.answers, exact.above, exact.worst,
              exact.below);
}

}  // namespace

TEST(solver_optimal_levels, WalkingMpcOneLevelShiftedAndExactGuesses) { check_family("one_level", false, 4); }

TEST(solver_optimal_levels, WalkingMpcHierarchyOfTimeShiftedAndExactGuesses) {
  check_family("hierarchy20", true, 4);
}

TEST(solver_optimal_levels, WalkingMpcNobodyNearShiftedAndExactGuesses) { check_family("walking", false, 0); }

TEST(solver_optimal_levels, DegenerateHierarchiesOfSmallDemandsFromExactAndNearlyExactGuesses) {
  sw::testing::DegenerateHierarchyOptions o;
  o.min_demand = kMinDemand;
  o.max_demand = kMaxDemand;
  std::mt19937 flip_rng(11);
  Tally exact, nearly;
  int certified = 0;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    const sw::Problem pb = sw::testing::degenerate_hierarchy(seed, o);
    const std::string id = "seed " + std::to_string(seed);
    const double scale = sw::testing::problem_scale(pb);
    const std::vector<double> f_ref = reference(pb, scale);
    ASSERT_FALSE(f_ref.empty()) << id << ": no reference solved";
    sw::LexLsSolver cold_solver, solver;
    const sw::Result cold = cold_solver.solve(pb);
    const sw::Result& re = solver.solve(pb, {&cold.active_set, &cold.x});
    const Comparison ce = compare(level_objectives(pb, re.x), f_ref, scale);
    EXPECT_FALSE(ce.above) << id << " exact: level " << ce.level << " above the optimum by " << ce.excess;
    exact.add(ce);
    certified += re.info.certified_levels == static_cast<int>(pb.levels.size()) && re.info.level_iterations == 0;
    const sw::ActiveSet near = sw::testing::flip_rows(pb, cold.active_set, kFlips, flip_rng);
    const sw::Result& rn = solver.solve(pb, {&near, &cold.x});
    const Comparison cn = compare(level_objectives(pb, rn.x), f_ref, scale);
    EXPECT_FALSE(cn.above) << id << " nearly exact: level " << cn.level << " above the optimum by " << cn.excess;
    nearly.add(cn);
  }
  std::printf("small demands: exact %d answers (%d certified), %d above the cascade (worst %.3g), %d below; nearly "
              "exact %d, %d above (worst %.3g), %d below\n",
              exact.answers, certified, exact.above, exact.worst, exact.below, nearly.answers, nearly.above,
              nearly.worst, nearly.below);
}
