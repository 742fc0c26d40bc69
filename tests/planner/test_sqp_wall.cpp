// Facing a wall of people, the fixed-timing problem and the nonlinear MPC's
// QP on a point box, rebuilt from the fixed-timing planner's periods, are
// the same lexicographic problem (problem_compare.hpp), and their answers
// have the same lexicographic objective.
#include "problem_compare.hpp"
#include "sqp.hpp"
#include "warm_start.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace safewalk::planner;
using namespace safewalk::planner::test;
namespace solver = safewalk::solver;

namespace {

constexpr double kTightTolerance = 1e-12;  // the solver's feasibility and dual tolerances

std::vector<Person> wall(double x, double speed) {
  std::vector<Person> out;
  for (int k = 0; k < 9; ++k) {
    Person p;
    p.id = static_cast<std::uint32_t>(k);
    p.position = Vec2(x, -4.0 + k * 1.0);
    p.velocity = Vec2(-speed, 0.0);
    p.radius = 0.5;
    out.push_back(p);
  }
  return out;
}

PlannerConfig tight(Strategy s) {
  PlannerConfig c = config_for(s);
  c.solver.feasibility_tolerance = kTightTolerance;
  c.solver.dual_tolerance = kTightTolerance;
  c.period_budget = PeriodBudget{0, 0};
  return c;
}

}  // namespace

namespace {

// The lexicographic comparison of objectives f and g (||v_l||^2 per level):
// the first level where they differ by more than `tol` (relative to 1 +
// the larger), -1 when none; `sign` +1 when f is the larger there.
int first_difference(const std::vector<double>& f, const std::vector<double>& g, double tol, int* sign) {
  for (std::size_t l = 0; l < f.size(); ++l)
    if (std::abs(f[l] - g[l]) > tol * (1 + std::max(f[l], g[l]))) {
      *sign = f[l] > g[l] ? 1 : -1;
      return static_cast<int>(l);
    }
  *sign = 0;
  return -1;
}

}  // namespace

TEST(SqpWallDiagnosis, Optimality) {
  for (Strategy strategy : {Strategy::MitigationRelaxed, Strategy::CollisionFirst}) {
    const PlannerConfig cfg = tight(strategy);
    PlannerConfig sqp_cfg = cfg;
    sqp_cfg.sqp.always = true;
    Planner fixed(cfg), sqp(sqp_cfg);
    fixed.set_goal(velocity_goal(0.5));
    sqp.set_goal(velocity_goal(0.5));
    PeriodReplica rep_f(cfg), rep_q(cfg);
    std::vector<Person> people = wall(4.0, 1.0);
    RobotState s = standing_state();
    const Hierarchy h = hierarchy_of(strategy);
    for (int k = 0; k < 40; ++k) {
      CrowdObservation o;
      o.seq = static_cast<std::uint64_t>(k);
      o.stamp = s.stamp;
      o.people = people;
      fixed.set_crowd(o);
      sqp.set_crowd(o);
      const Plan a = fixed.plan(s);
      const Plan b = sqp.plan(s);
      double d = 0;
      for (std::size_t i = 0; i < std::min(a.samples.size(), b.samples.size()); ++i)
        d = std::max({d, (a.samples[i].com - b.samples[i].com).norm(), (a.samples[i].cop - b.samples[i].cop).norm()});
      std::printf("%s %2d: plans %.3g m;", to_string(strategy), k, d);
      for (int who = 0; who < 2; ++who) {
        PeriodReplica& rep = who == 0 ? rep_f : rep_q;
        const Plan& p = who == 0 ? a : b;
        PeriodData& data = rep.prepare(s, o, Vec2(0.5, 0.0));
        ProblemBuilder fb(cfg, h, rep.slots());
        fb.build(data);
        solver::LexLsSolver lex(cfg.solver);
        const solver::Result& r = lex.solve(fb.problem());
        const std::vector<double> opt = level_objective(fb.problem(), r.x);
        const Eigen::VectorXd x = builder_variables(p, cfg, fb.footstep_variables());
        const std::vector<double> mine = level_objective(fb.problem(), x);
        int sign = 0;
        const int l = first_difference(mine, opt, 1e-9, &sign);
        const Conditioning cx = conditioning(fb.problem(), r.x);
        std::printf("  %s: |x - x*| %.3g, apart at %d (%s), cold kkt %.2g, left %d, worst %.2g at %d", who == 0 ? "fixed" : "sqp",
                    (x - r.x).norm(), l, sign > 0 ? "worse" : sign < 0 ? "better" : "-", r.info.kkt_residual, cx.left,
                    cx.worst_ratio, cx.worst_level);
        rep.published(p);
      }
      std::printf("\n");
      advance(s, a, cfg);
      for (Person& q : people) q.position += cfg.mpc.tau * q.velocity;
    }
  }
}

TEST(SqpWallDiagnosis, DISABLED_Dump) {
  for (Strategy strategy : {Strategy::MitigationRelaxed, Strategy::CollisionFirst}) {
    const PlannerConfig cfg = tight(strategy);
    PlannerConfig sqp_cfg = cfg;
    sqp_cfg.sqp.always = true;
    Planner fixed(cfg), sqp(sqp_cfg);
    fixed.set_goal(velocity_goal(0.5));
    sqp.set_goal(velocity_goal(0.5));
    PeriodReplica replica(cfg);
    std::vector<Person> people = wall(4.0, 1.0);
    RobotState s = standing_state();
    const Hierarchy h = hierarchy_of(strategy);
    std::unique_ptr<HierarchySolver> shadow_fixed;
    std::unique_ptr<SqpSolver> shadow_sqp;
    for (int k = 0; k < 40; ++k) {
      CrowdObservation o;
      o.seq = static_cast<std::uint64_t>(k);
      o.stamp = s.stamp;
      o.people = people;
      fixed.set_crowd(o);
      sqp.set_crowd(o);
      PeriodData& data = replica.prepare(s, o, Vec2(0.5, 0.0));
      const Plan a = fixed.plan(s);
      const Plan b = sqp.plan(s);
      if (!shadow_fixed || shadow_fixed->builder().person_slots() != replica.slots()) {
        shadow_fixed = std::make_unique<HierarchySolver>(cfg, h, replica.slots());
        shadow_sqp = std::make_unique<SqpSolver>(sqp_cfg, h, replica.slots());
      }
      const SolveClock now{s.stamp, s.stamp - s.step_elapsed};
      PeriodData d1 = data, d2 = data;
      const solver::Result rf = shadow_fixed->solve(d1, cfg.mpc.horizon_samples, now);
      shadow_fixed->remember(rf, now);
      const WarmGuess guess = shadow_fixed->warm_guess();
      const solver::Result rq = shadow_sqp->solve(d2, cfg.mpc.horizon_samples, now, cfg.mpc.tau);
      shadow_sqp->remember(now);
      double d = 0;
      for (std::size_t i = 0; i < std::min(a.samples.size(), b.samples.size()); ++i)
        d = std::max({d, (a.samples[i].com - b.samples[i].com).norm(), (a.samples[i].cop - b.samples[i].cop).norm()});
      ProblemBuilder fb(cfg, h, replica.slots());
      fb.build(data);
      SqpProblem sp(cfg, h, replica.slots());
      SqpBox box;
      box.tau = {cfg.mpc.tau, cfg.mpc.tau};
      box.theta.assign(static_cast<std::size_t>(sp.footstep_variables()), Interval{s.support.theta, s.support.theta});
      Eigen::VectorXd z = Eigen::VectorXd::Zero(sp.num_variables());
      z(sp.tau_var()) = cfg.mpc.tau;
      for (int j = 1; j <= sp.footstep_variables(); ++j) z(sp.theta_var(j)) = s.support.theta;
      sp.build(data, cfg.mpc.tau, box, z);
      const FreeMap m = free_map(sp, cfg, z);
      std::printf("%s period %d: plans differ by %.3g m (%s | %s)\n", to_string(strategy), k, d,
                  to_string(a.status), to_string(b.status));
      for (int l = 0; l < static_cast<int>(fb.problem().levels.size()); ++l) {
        const LevelDifference ld = compare_level(fb, sp, m, l);
        if (ld.same()) continue;
        std::printf("  level %d: terms %d | %d, only fixed %zu, only sqp %zu, weight ratio %.6g..%.6g, consts %d\n", l,
                    ld.terms_fixed, ld.terms_sqp, ld.only_fixed.size(), ld.only_sqp.size(), ld.min_ratio, ld.max_ratio,
                    ld.constant_violations);
        for (std::size_t t = 0; t < std::min<std::size_t>(ld.only_fixed.size(), 4); ++t)
          std::printf("    fixed: %s\n", describe(ld.only_fixed[t]).c_str());
        for (std::size_t t = 0; t < std::min<std::size_t>(ld.only_sqp.size(), 4); ++t)
          std::printf("    sqp:   %s\n", describe(ld.only_sqp[t]).c_str());
        if (ld.max_ratio > ld.min_ratio * (1 + kSameWeight))
          std::printf("    ratio min at %s, max at %s\n", describe(ld.min_ratio_term).c_str(),
                      describe(ld.max_ratio_term).c_str());
      }
      if (d > 1e-7) {
        const int J = fb.footstep_variables();
        solver::Settings st = cfg.solver;
        std::vector<std::pair<std::string, Eigen::VectorXd>> answers;
        answers.push_back({"fixed planner", builder_variables(a, cfg, J)});
        answers.push_back({"sqp planner", builder_variables(b, cfg, J)});
        answers.push_back({"fixed shadow", rf.x});
        answers.push_back({"sqp shadow", rq.x});
        std::printf("  fixed shadow: guess %d, certified %d, level iterations %d, changes %d, kkt %.3g, primal %.3g\n",
                    static_cast<int>(guess), rf.info.certified_levels, rf.info.level_iterations,
                    rf.info.active_set_changes, rf.info.kkt_residual, rf.info.primal_residual);
        std::printf("  planner stats: periodic %u certified %u wrong rows %u\n", a.stats.periodic_guesses,
                    a.stats.periodic_certified, a.stats.guess_wrong_rows);
        solver::LexLsSolver lex(st);
        answers.push_back({"fixed cold lexls", lex.solve(fb.problem()).x});
        Eigen::VectorXd x;
        to_builder_variables(sp, cfg, lex.solve(sp.problem()).x, x);
        answers.push_back({"sqp cold lexls", x});
        solver::CascadeSolver cas(st);
        answers.push_back({"fixed cold cascade", cas.solve(fb.problem()).x});
        to_builder_variables(sp, cfg, cas.solve(sp.problem()).x, x);
        answers.push_back({"sqp cold cascade", x});
        for (const auto& [name, xa] : answers) {
          const std::vector<double> f = level_objective(fb.problem(), xa);
          std::printf("  %-20s |x - x_fixed| %.3g, levels:", name.c_str(), (xa - answers[0].second).norm());
          for (double v : f) std::printf(" %.10g", v);
          std::printf("\n");
        }
      }
      replica.published(a);
      advance(s, a, cfg);
      for (Person& p : people) p.position += cfg.mpc.tau * p.velocity;
    }
  }
}
