// Facing a wall of people at zero width (tests/planner/test_sqp_fixed.cpp's
// wall scenario), period 36 of mitigation_relaxed (Hierarchy 4) tests the
// solver's certification: the two formulations pose the same lexicographic
// problem (problem_compare.hpp, term by term), whose optimum is unique and
// well conditioned; four cold solves (LexLsSolver and CascadeSolver, each
// formulation) agree on it, and both planners' plans are it. A
// certification that accepts a level's stationarity to an absolute 1e-6
// stops the fixed-timing planner's warm-started solve 0.30 m short of it,
// level 10 above its optimum (docs/safe_sqp.md).
//
// PeriodByPeriod... prints every period of the scenario for Hierarchies 4
// and 5 (build/bin/test_planner_sqp_wall --gtest_filter='*PeriodByPeriod*')
// and checks that no plan is lexicographically better than a converged
// cold solve of its period's problem.
#include "problem_compare.hpp"
#include "warm_start.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace safewalk::planner;
using namespace safewalk::planner::test;
namespace solver = safewalk::solver;

namespace {

constexpr double kTightTolerance = 1e-12;   // the solver's feasibility and dual tolerances (as test_sqp_fixed.cpp)
constexpr double kSamePlan = 1e-7;          // m (the jerks in mpc.jerk_unit): the same answer
constexpr int kPeriods = 40;                // test_sqp_fixed.cpp's wall scenario
constexpr int kPartingPeriod = 36;          // the period whose solve an absolute certification tolerance stops short
constexpr double kWellConditioned = 1e-3;   // Conditioning::worst_ratio at period 36: 0.037
constexpr double kWalkSpeed = 0.5;          // m/s, the reference
constexpr double kWallX = 4.0, kWallSpeed = 1.0;  // m, m/s

PlannerConfig tight(Strategy s) {
  PlannerConfig c = config_for(s);
  c.solver.feasibility_tolerance = kTightTolerance;
  c.solver.dual_tolerance = kTightTolerance;
  c.period_budget = PeriodBudget{0, 0};
  return c;
}

CrowdObservation observation(int k, double stamp, const std::vector<Person>& people) {
  CrowdObservation o;
  o.seq = static_cast<std::uint64_t>(k);
  o.stamp = stamp;
  o.people = people;
  return o;
}

double plan_difference(const Plan& a, const Plan& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(a.samples.size(), b.samples.size()); ++i)
    d = std::max({d, (a.samples[i].com - b.samples[i].com).norm(),
                  (a.samples[i].com_velocity - b.samples[i].com_velocity).norm(),
                  (a.samples[i].cop - b.samples[i].cop).norm()});
  return d;
}

void print_levels(const char* name, const std::vector<double>& f) {
  std::printf("  %-28s", name);
  for (double v : f) std::printf(" %.10g", v);
  std::printf("\n");
}

}  // namespace

TEST(SqpWall, Hierarchy4Period36IsTheUniqueOptimumInBothFormulations) {
  const PlannerConfig cfg = tight(Strategy::MitigationRelaxed);
  PlannerConfig sqp_cfg = cfg;
  sqp_cfg.sqp.always = true;
  Planner fixed(cfg), sqp(sqp_cfg);
  fixed.set_goal(velocity_goal(kWalkSpeed));
  sqp.set_goal(velocity_goal(kWalkSpeed));
  PeriodReplica replica(cfg);
  // The fixed-timing planner's hierarchy solver, fed the same periods: its
  // guess and answer are the planner's (checked below).
  std::unique_ptr<HierarchySolver> shadow;
  std::vector<Person> people = wall_of_people(kWallX, kWallSpeed);
  RobotState s = standing_state();
  const Hierarchy h = hierarchy_of(Strategy::MitigationRelaxed);
  for (int k = 0; k <= kPartingPeriod; ++k) {
    const CrowdObservation o = observation(k, s.stamp, people);
    ASSERT_EQ(fixed.set_crowd(o), "");
    ASSERT_EQ(sqp.set_crowd(o), "");
    const Plan a = fixed.plan(s);
    const Plan b = sqp.plan(s);
    PeriodData& data = replica.prepare(s, o, Vec2(kWalkSpeed, 0.0));
    if (!shadow || shadow->builder().person_slots() != replica.slots())
      shadow = std::make_unique<HierarchySolver>(cfg, h, replica.slots());
    const SolveClock now{s.stamp, s.stamp - s.step_elapsed};
    PeriodData shadow_data = data;
    const solver::Result& rs = shadow->solve(shadow_data, cfg.mpc.horizon_samples, now);
    const int J = shadow->builder().footstep_variables();
    const Eigen::VectorXd xa = builder_variables(a, cfg, J), xb = builder_variables(b, cfg, J);
    EXPECT_LE((rs.x - xa).norm(), kSamePlan) << "period " << k << ": the shadow solve is not the planner's";
    if (k < kPartingPeriod) {
      EXPECT_LE(plan_difference(a, b), kSamePlan) << "period " << k;
      shadow->remember(rs, now);
      replica.published(a);
      advance(s, a, cfg);
      for (Person& p : people) p.position += cfg.mpc.tau * p.velocity;
      continue;
    }
    // Period 36. The same lexicographic problem, term by term.
    const PeriodProblems pp(cfg, h, replica.slots(), data);
    const ProblemBuilder& fb = pp.fixed;
    const SqpProblem& sp = pp.qp;
    for (int l = 0; l < pp.levels(); ++l) EXPECT_TRUE(pp.level(l).same()) << "level " << l;
    // Four cold solves at 1e-12: one answer.
    solver::LexLsSolver lex(cfg.solver);
    solver::CascadeSolver cascade(cfg.solver);
    const Eigen::VectorXd x_lex = lex.solve(fb.problem()).x;
    Eigen::VectorXd x_lex_qp, x_cascade_qp;
    to_builder_variables(sp, cfg, lex.solve(sp.problem()).x, x_lex_qp);
    const Eigen::VectorXd x_cascade = cascade.solve(fb.problem()).x;
    to_builder_variables(sp, cfg, cascade.solve(sp.problem()).x, x_cascade_qp);
    const std::vector<double> opt = level_objective(fb.problem(), x_lex);
    bool worse = false;
    const Eigen::VectorXd* const others[] = {&x_lex_qp, &x_cascade, &x_cascade_qp};
    for (const Eigen::VectorXd* x : others) {
      EXPECT_LE((*x - x_lex).norm(), kSamePlan);
      EXPECT_LT(first_level_apart(level_objective(fb.problem(), *x), opt, &worse), 0);
    }
    // Unique and well conditioned: no null space left, every level's held
    // rows far from singular in the null space of the earlier levels'.
    const Conditioning c = conditioning(fb.problem(), x_lex);
    EXPECT_EQ(c.left, 0);
    EXPECT_GE(c.worst_ratio, kWellConditioned) << "level " << c.worst_level;
    EXPECT_LT(edge_level(opt), 0);
    // Both planners' plans are the optimum: the fixed-timing planner's
    // warm-started solve, from its shifted guess, reaches it too.
    EXPECT_LE((xb - x_lex).norm(), kSamePlan);
    EXPECT_LE((xa - x_lex).norm(), kSamePlan);
    const std::vector<double> fa = level_objective(fb.problem(), xa);
    const int apart = first_level_apart(fa, opt, &worse);
    EXPECT_LT(apart, 0) << "the fixed-timing plan " << (worse ? "worse" : "better") << " than the optimum at level "
                        << apart;
    std::printf("period %d: plans %.3g m apart; optimum unique (null space left %d), worst sigma ratio %.3g (level %d)\n",
                kPartingPeriod, plan_difference(a, b), c.left, c.worst_ratio, c.worst_level);
    std::printf("  fixed-timing solve: status %s, KKT residual %.3g, primal residual %.3g, %d levels certified, "
                "%d level iterations, %d active-set changes; |x - x*| = %.3g, first level apart %d\n",
                solver::to_string(rs.info.status), rs.info.kkt_residual, rs.info.primal_residual,
                rs.info.certified_levels, rs.info.level_iterations, rs.info.active_set_changes, (xa - x_lex).norm(),
                apart);
    print_levels("optimum ||v_l||^2:", opt);
    print_levels("fixed-timing plan ||v_l||^2:", fa);
    // From the same guess, the solver gives the planner's answer again.
    solver::LexLsSolver warm(cfg.solver);
    const solver::WarmStart ws{&shadow->warm_set(), &shadow->warm_x()};
    const solver::Result& rw = warm.solve(fb.problem(), ws);
    EXPECT_LE((rw.x - rs.x).norm(), kSamePlan);
    std::printf("  the same problem from the same guess: KKT residual %.3g, |x - x*| = %.3g\n", rw.info.kkt_residual,
                (rw.x - x_lex).norm());
  }
}

namespace {

// The first level where f and g differ by more than kSameObjective, -1 when
// none; *sign +1 when f is the larger there.
int first_difference(const std::vector<double>& f, const std::vector<double>& g, int* sign) {
  bool worse = false;
  const int l = first_level_apart(f, g, &worse);
  *sign = l < 0 ? 0 : worse ? 1 : -1;
  return l;
}

}  // namespace

// Every period of the wall for Hierarchies 4 and 5: how far the plans are
// apart, how far the two planners' periods' data are (the normals), and
// for each planner (its own periods rebuilt) how far its plan is
// from the cold optimum of its fixed-timing problem, the first level where
// their objectives part, the cold solve's KKT residual, the null space left
// and the worst conditioning; the QP's cold answer when it parts from it.
TEST(SqpWall, PeriodByPeriodNoPlanBeatsAConvergedColdOptimum) {
  for (Strategy strategy : {Strategy::MitigationRelaxed, Strategy::CollisionFirst}) {
    const PlannerConfig cfg = tight(strategy);
    PlannerConfig sqp_cfg = cfg;
    sqp_cfg.sqp.always = true;
    Planner fixed(cfg), sqp(sqp_cfg);
    fixed.set_goal(velocity_goal(kWalkSpeed));
    sqp.set_goal(velocity_goal(kWalkSpeed));
    PeriodReplica rep_f(cfg), rep_q(cfg);
    std::vector<Person> people = wall_of_people(kWallX, kWallSpeed);
    RobotState s = standing_state();
    const Hierarchy h = hierarchy_of(strategy);
    for (int k = 0; k < kPeriods; ++k) {
      const CrowdObservation o = observation(k, s.stamp, people);
      fixed.set_crowd(o);
      sqp.set_crowd(o);
      const Plan a = fixed.plan(s);
      const Plan b = sqp.plan(s);
      std::printf("%s %2d: plans %.3g m;", to_string(strategy), k, plan_difference(a, b));
      const PeriodData* datas[2] = {nullptr, nullptr};
      for (int who = 0; who < 2; ++who) {
        PeriodReplica& rep = who == 0 ? rep_f : rep_q;
        const Plan& p = who == 0 ? a : b;
        PeriodData& data = rep.prepare(s, o, Vec2(kWalkSpeed, 0.0));
        datas[who] = &rep.data();
        const PeriodProblems pp(cfg, h, rep.slots(), data);
        const ProblemBuilder& fb = pp.fixed;
        const SqpProblem& sp = pp.qp;
        solver::LexLsSolver lex(cfg.solver);
        const solver::Result r = lex.solve(fb.problem());
        const std::vector<double> opt = level_objective(fb.problem(), r.x);
        const Eigen::VectorXd x = builder_variables(p, cfg, fb.footstep_variables());
        int sign = 0;
        const int l = first_difference(level_objective(fb.problem(), x), opt, &sign);
        const Conditioning cx = conditioning(fb.problem(), r.x);
        // A converged cold solve is the lexicographic optimum: no plan is
        // lexicographically better than it (it can be worse: a warm solve
        // that stopped short).
        if (r.info.status == solver::Status::Solved && r.info.kkt_residual <= kConverged) {
          EXPECT_FALSE(l >= 0 && sign < 0) << to_string(strategy) << " period " << k << (who == 0 ? " fixed" : " sqp")
                                           << ": the plan beats the cold optimum at level " << l;
        }
        std::printf("  %s: |x - x*| %.3g, apart at %d (%s), cold KKT %.2g, left %d, worst %.2g at %d, edge %d",
                    who == 0 ? "fixed" : "sqp", (x - r.x).norm(), l, sign > 0 ? "worse" : sign < 0 ? "better" : "-",
                    r.info.kkt_residual, cx.left, cx.worst_ratio, cx.worst_level, edge_level(opt));
        const solver::Result& rq = lex.solve(sp.problem());
        Eigen::VectorXd xq;
        to_builder_variables(sp, cfg, rq.x, xq);
        const std::vector<double> fq = level_objective(fb.problem(), xq);
        if (first_difference(fq, opt, &sign) >= 0) {
          std::printf("\n   QP cold: KKT %.2g, |xq - x*| %.3g\n", rq.info.kkt_residual, (xq - r.x).norm());
          print_levels(" reference ||v_l||^2:", opt);
          print_levels(" QP's answer ||v_l||^2:", fq);
        }
        rep.published(p);
      }
      std::printf("  data apart %.3g\n", data_difference(*datas[0], *datas[1]));
      advance(s, a, cfg);
      for (Person& q : people) q.position += cfg.mpc.tau * q.velocity;
    }
  }
}
