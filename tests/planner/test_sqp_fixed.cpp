// The nonlinear MPC's QP (sqp_problem.hpp) with both intervals zero is the
// fixed-timing problem in other variables (accelerations, the constant parts
// of the feet, a pinned tau and pinned yaws): two planners, one forced onto
// the nonlinear formulation (sqp.always), answer the same states of a closed
// loop with the same plans, period for period, for every strategy, walking
// alone and among people. Among people (an oncoming crowd, a wall of
// people) a referee (problem_compare.hpp) rebuilds each planner's periods,
// compares both formulations' problems term by term and solves them cold:
// plans that differ must be explained (explain() below).
#include "closed_loop.hpp"
#include "problem_compare.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

constexpr double kSameTolerance = 1e-7;  // m (and m/s, m/s^2): "the same plan"
constexpr Strategy kAll[] = {Strategy::EmergencyStop, Strategy::DeferrableStop, Strategy::Mitigation,
                             Strategy::MitigationRelaxed, Strategy::CollisionFirst};

struct Comparison {
  int periods = 0;
  int planned = 0;       // periods where both answered with samples
  int with_people = 0;   // of them, with someone in view
  double worst = 0.0;       // largest difference of a sample's CoM, CoM velocity or CoP
  double worst_foot = 0.0;  // largest difference of a footstep's position
  // Scenario::refereed: the periods whose plans differ, by what explains it.
  int stopped_short = 0;  // a plan lexicographically worse than its problem's well-determined optimum
  int round_off = 0;      // the same data, an optimum not well determined (ill-conditioned, not unique, ...)
  int parted = 0;         // the periods' data apart after plans that differed
  int normals_tie = 0;    // the periods' data apart after equal plans (a tie of the normals' rule)
  int followed = 0;       // emergencies following last safe plans that differed
  int first_round_off = -1;
  int judged = 0;           // refereed periods whose plans are solves of the period (no emergency)
  int well_determined = 0;  // judgements (two per judged period) of a well-determined optimum
  std::string stopped;      // which plan stopped short, where
  std::string ties;         // the periods of normals_tie
};

double sample_difference(const Plan& a, const Plan& b) {
  double worst = 0.0;
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < n; ++i) {
    worst = std::max(worst, (a.samples[i].com - b.samples[i].com).norm());
    worst = std::max(worst, (a.samples[i].com_velocity - b.samples[i].com_velocity).norm());
    worst = std::max(worst, (a.samples[i].cop - b.samples[i].cop).norm());
  }
  return worst;
}

double foot_difference(const Plan& a, const Plan& b) {
  double worst = 0.0;
  const std::size_t m = std::min(a.footsteps.size(), b.footsteps.size());
  for (std::size_t j = 0; j < m; ++j) worst = std::max(worst, (a.footsteps[j].position - b.footsteps[j].position).norm());
  return worst;
}

// What a comparison varies on the shipped configuration.
struct Scenario {
  std::vector<Person> crowd;
  int periods = 60;
  double vx = 0.5;
  int stop_at = -1;  // period from which the goal is to stop (-1: never)
  double position_uncertainty = 0.0, velocity_uncertainty = 0.0;
  bool split_uncertainty = false;
  double max_jerk = 0.0;
  // The solver's feasibility and dual tolerances. At the shipped 1e-9 a row
  // within round-off of its bound, or a multiplier within 1e-9 of 0, counts
  // either way: the two formulations then part by up to 2.4e-6 m on some
  // walking periods, and a footstep that only the CoP-centring objective
  // places (weight 0.1) by up to 4 mm among people, in either direction (a
  // cold solve of the fixed-timing problem sides with one or the other).
  double tolerance = 1e-12;
  // Footsteps: as the samples (the deferrable stop's facing a wall of
  // people too, below).
  double foot_tolerance = kSameTolerance;
  // The samples: "the same plan" but for the deferrable stop facing a wall
  // of people (below).
  double sample_tolerance = kSameTolerance;
  // Plans that differ by more than the tolerances are explained
  // (problem_compare.hpp's Referee, below) rather than failed.
  bool refereed = false;
};

// Why the two planners' plans of a period differ (Scenario::refereed), from
// the referee's judgements of each (its own period's problems rebuilt):
// - the two periods' data differ (the linearization normals): after a
//   period whose plans differed (the normals follow each planner's last
//   plan: "parted"), or after equal plans ("a tie": crowd_prediction.cpp
//   takes the last plan's CoM for the normal when it is at least D from the
//   person, which a plan touching the disc is to round-off, 1e-16 m either
//   side); each plan must then be its own problem's optimum wherever that
//   is well determined (or lexicographically worse: stopped short);
// - the same data, one plan the optimum of the fixed-timing problem (a cold
//   solve) and the other lexicographically worse: the other's
//   warm-started solve stopped short of the optimum;
// - the same data, an optimum that is not well determined (a null space
//   left, a level's held rows in the null space of the earlier levels'
//   with sigma_min / sigma_max below kIllConditioned, a level at the edge
//   of its feasibility, or a cold solve that is no reference): which
//   answer the solver finds is decided by round-off.
// Anything else fails: a plan better than its problem's optimum, two
// optima of one well-determined problem, neither plan its optimum.
void explain(const Judgement& jf, const Judgement& jq, bool after_difference, bool data_apart, int k,
             Comparison& c) {
  const auto stopped_short = [&](const Judgement& off, const char* which) {
    EXPECT_TRUE(off.worse) << "period " << k << ": a plan better than its problem's optimum at level " << off.apart;
    ++c.stopped_short;
    c.stopped += " period " + std::to_string(k) + " (" + which + " plan, level " + std::to_string(off.apart) + ")";
  };
  if (data_apart) {
    if (after_difference) {
      ++c.parted;
    } else {
      ++c.normals_tie;
      c.ties += " " + std::to_string(k);
    }
    if (jf.well_determined() && !jf.optimal()) stopped_short(jf, "fixed-timing");
    if (jq.well_determined() && !jq.optimal()) stopped_short(jq, "nonlinear");
    return;
  }
  if (!jf.well_determined() || !jq.well_determined()) {
    ++c.round_off;
    if (c.first_round_off < 0) c.first_round_off = k;
    return;
  }
  EXPECT_FALSE(jf.optimal() && jq.optimal()) << "period " << k << ": two optima of one well-determined problem";
  EXPECT_TRUE(jf.optimal() || jq.optimal()) << "period " << k << ": neither plan is its problem's optimum";
  if (!jf.optimal()) stopped_short(jf, "fixed-timing");
  if (!jq.optimal()) stopped_short(jq, "nonlinear");
}

// Both planners answer the states of the first one's closed loop.
Comparison compare(Strategy strategy, const Scenario& sc) {
  const double tolerance = sc.sample_tolerance;
  PlannerConfig fixed_cfg = config_for(strategy);
  fixed_cfg.solver.feasibility_tolerance = sc.tolerance;
  fixed_cfg.solver.dual_tolerance = sc.tolerance;
  // No period budget: the two formulations' solves start from other guesses
  // and use other amounts of work (a budget could stop one and not the other).
  fixed_cfg.period_budget = PeriodBudget{0, 0};
  fixed_cfg.crowd.position_uncertainty = sc.position_uncertainty;
  fixed_cfg.crowd.velocity_uncertainty = sc.velocity_uncertainty;
  fixed_cfg.crowd.split_uncertainty = sc.split_uncertainty;
  fixed_cfg.mpc.max_jerk = sc.max_jerk;
  PlannerConfig sqp_cfg = fixed_cfg;
  sqp_cfg.sqp.always = true;
  Planner fixed(fixed_cfg), sqp(sqp_cfg);
  fixed.set_goal(velocity_goal(sc.vx));
  sqp.set_goal(velocity_goal(sc.vx));
  std::vector<Person> people = sc.crowd;
  RobotState s = standing_state();
  EXPECT_TRUE(!sc.refereed || sc.stop_at < 0);  // the referee's periods have a velocity goal
  Comparison c;
  Referee referee_fixed(fixed_cfg, strategy), referee_sqp(fixed_cfg, strategy);
  bool after_difference = false, ever_apart = false;
  for (int k = 0; k < sc.periods; ++k) {
    if (k == sc.stop_at) {
      WalkGoal g;
      g.mode = GoalMode::Stop;
      fixed.set_goal(g);
      sqp.set_goal(g);
    }
    EXPECT_EQ(observe(fixed, people, static_cast<std::uint64_t>(k), s.stamp), "");
    EXPECT_EQ(observe(sqp, people, static_cast<std::uint64_t>(k), s.stamp), "");
    const Plan a = fixed.plan(s);
    const Plan& b = sqp.plan(s);
    ++c.periods;
    EXPECT_EQ(a.status, b.status) << to_string(strategy) << " period " << k << ": " << a.message << " | "
                                  << b.message;
    EXPECT_EQ(a.samples.size(), b.samples.size()) << "period " << k;
    EXPECT_EQ(a.footsteps.size(), b.footsteps.size()) << "period " << k;
    EXPECT_EQ(a.collision_delay, b.collision_delay) << "period " << k;
    EXPECT_EQ(b.sqp.method, "fixed");
    if (!a.samples.empty() && !b.samples.empty()) {
      ++c.planned;
      if (a.collision_delay >= 0 || !people.empty()) ++c.with_people;
      const double d = sample_difference(a, b), f = foot_difference(a, b);
      c.worst = std::max(c.worst, d);
      c.worst_foot = std::max(c.worst_foot, f);
      const bool same = d <= tolerance && f <= sc.foot_tolerance;
      if (!sc.refereed) {
        EXPECT_LE(d, tolerance) << to_string(strategy) << " period " << k;
        EXPECT_LE(f, sc.foot_tolerance) << to_string(strategy) << " period " << k;
      }
      if (sc.refereed) {
        CrowdObservation o;
        o.seq = static_cast<std::uint64_t>(k);
        o.stamp = s.stamp;
        o.people = people;
        bool judged_f = false, judged_q = false;
        const Judgement jf = referee_fixed.judge(s, o, Vec2(sc.vx, 0.0), a, &judged_f);
        const Judgement jq = referee_sqp.judge(s, o, Vec2(sc.vx, 0.0), b, &judged_q);
        EXPECT_EQ(judged_f, judged_q) << "period " << k;
        const bool data_apart = data_difference(referee_fixed.data(), referee_sqp.data()) > kSameData;
        if (!judged_f || !judged_q) {
          // An emergency: its plan is the last safe one's rest (or a hold, a stop).
          EXPECT_TRUE(same || ever_apart) << "period " << k << ": an emergency plan apart after equal plans";
          if (!same) ++c.followed;
        } else {
          EXPECT_TRUE(jf.same_problem) << to_string(strategy) << " period " << k << ", the fixed-timing planner's: "
                                       << jf.difference;
          EXPECT_TRUE(jq.same_problem) << to_string(strategy) << " period " << k << ", the nonlinear formulation's: "
                                       << jq.difference;
          // Solved cold, the two formulations' problems have the same
          // lexicographic optimum wherever it is well determined.
          for (const Judgement* j : {&jf, &jq}) {
            if (!j->well_determined()) continue;
            ++c.well_determined;
            EXPECT_LT(j->qp_apart, 0) << to_string(strategy) << " period " << k
                                      << ": the QP's cold optimum is not the fixed-timing problem's at level "
                                      << j->qp_apart << " (" << j->qp_value << " against " << j->value << ", "
                                      << j->qp_distance << " apart)";
          }
          // Equal plans of a well-determined optimum are it (the referee
          // rebuilt the planners' periods).
          for (const Judgement* j : {&jf, &jq}) {
            if (same && j->well_determined()) {
              EXPECT_TRUE(j->optimal()) << to_string(strategy) << " period " << k;
            }
          }
          if (!same) explain(jf, jq, after_difference, data_apart, k, c);
          ++c.judged;
        }
        ever_apart = ever_apart || !same;
        after_difference = !same;
      }
    }
    advance(s, a, fixed_cfg);
    for (Person& p : people) p.position += fixed_cfg.mpc.tau * p.velocity;
  }
  return c;
}

void print(const char* what, Strategy s, const Comparison& c) {
  std::printf("%-20s %-20s %3d periods (%3d planned, %3d among people), worst difference %.3g m (feet %.3g m)\n",
              to_string(s), what, c.periods, c.planned, c.with_people, c.worst, c.worst_foot);
  if (c.judged > 0)
    std::printf("%-20s %-20s plans apart: %d stopped short, %d decided by round-off (first: period %d), %d normals "
                "apart at a tie (periods%s), %d parted, %d emergencies following them; %d of %d optima well "
                "determined\n",
                to_string(s), what, c.stopped_short, c.round_off, c.first_round_off, c.normals_tie, c.ties.c_str(),
                c.parted, c.followed, c.well_determined, 2 * c.judged);
  if (!c.stopped.empty()) std::printf("%-20s %-20s stopped short:%s\n", to_string(s), what, c.stopped.c_str());
}

}  // namespace

TEST(SqpAtZeroWidth, WalkingAloneGivesTheFixedTimingPlans) {
  for (Strategy s : kAll) {
    Scenario sc;
    sc.stop_at = 40;  // then stops: the rest rows, the settling schedule
    const Comparison c = compare(s, sc);
    EXPECT_EQ(c.planned, c.periods);
    print("walking, then stop", s, c);
  }
}

TEST(SqpAtZeroWidth, InACrowdGivesTheFixedTimingPlans) {
  for (Strategy s : kAll) {
    Scenario sc;
    sc.crowd = oncoming_crowd(16, 3);
    sc.position_uncertainty = 0.1;
    sc.velocity_uncertainty = 0.1;
    sc.refereed = true;
    const Comparison c = compare(s, sc);
    EXPECT_GT(c.with_people, 0);
    print("oncoming crowd", s, c);
  }
}

// Facing the wall every strategy's plans are refereed (Scenario::refereed,
// explain() above), samples and footsteps at 1e-7. The deferrable stop's
// shortened horizons part by 2.6 mm on periods 25, 26 and 28: the two
// periods' normals differ by 0.03 (person 4 at sample 11 of period 25 is
// D from the last plan's CoM to 2e-16 m, on one side in one planner's
// last plan and on the other in the other's), each plan is the unique
// optimum of its own problem; the emergencies after them follow last
// plans that differ. mitigation_relaxed's plans agree to 1e-7 on every
// period (its period 36 tests the solver's certification:
// test_sqp_wall.cpp); collision-first's agree on periods 0-36 and part
// from 37 on, where the normals meet a tie and Hierarchy 5's problems, at
// the edge of their feasibility or ill-conditioned, move their answers by
// metres.
TEST(SqpAtZeroWidth, FacingAWallOfPeopleGivesTheFixedTimingPlans) {
  for (Strategy s : kAll) {
    Scenario sc;
    sc.crowd = wall_of_people(4.0, 1.0);
    sc.periods = 40;
    sc.refereed = true;
    const Comparison c = compare(s, sc);
    EXPECT_GT(c.with_people, 0);
    print("wall of people", s, c);
  }
}

TEST(SqpAtZeroWidth, SplitUncertaintyAndJerkBoundGiveTheFixedTimingPlans) {
  Scenario sc;
  sc.crowd = oncoming_crowd(16, 5);
  sc.position_uncertainty = 0.15;
  sc.velocity_uncertainty = 0.1;
  sc.split_uncertainty = true;
  sc.max_jerk = 30.0;
  sc.refereed = true;
  const Comparison c = compare(Strategy::Mitigation, sc);
  EXPECT_GT(c.with_people, 0);
  print("split, jerk bound", Strategy::Mitigation, c);
}
