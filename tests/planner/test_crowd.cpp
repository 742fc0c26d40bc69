// Walking in a crowd: hand-built scenarios with known answers, and the
// guarantees of every strategy's plans in an oncoming crowd.
#include "closed_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

const Strategy kAll[] = {Strategy::EmergencyStop, Strategy::DeferrableStop, Strategy::Mitigation,
                         Strategy::MitigationRelaxed, Strategy::CollisionFirst};

struct WorldResult {
  bool collided = false;
  double collision_time = 0;
  double robot_velocity = 0;   // n . c_dot, n from robot to person
  double person_velocity = 0;  // -n . m_dot
  double first_alarm = -1;
  double min_clearance = 1e9;  // |c - m| - (D_robot + D_person)
  std::vector<LoopRecord> run;
};

// Closed loop with inattentive people (assumption 6) perceived every period;
// stops at the first collision (section 8.2).
WorldResult walk(Planner& planner, std::vector<Person> people, double duration, double vx = 0.5) {
  WalkGoal g;
  g.mode = GoalMode::Velocity;
  g.velocity = Vec2(vx, 0);
  planner.set_goal(g);
  const PlannerConfig& cfg = planner.config();
  WorldResult w;
  RobotState s = standing_state();
  const int steps = static_cast<int>(std::lround(duration / cfg.mpc.tau));
  for (int k = 0; k < steps; ++k) {
    CrowdObservation o;
    o.seq = k;
    o.stamp = s.stamp;
    o.people = people;
    EXPECT_EQ(planner.set_crowd(o), "");
    for (const Person& p : people) {
      const double d = (p.position - s.com).norm();
      w.min_clearance = std::min(w.min_clearance, d - (cfg.robot.robot_radius + p.radius));
      if (d < cfg.robot.robot_radius + p.radius) {
        const Vec2 n = (p.position - s.com) / d;
        w.collided = true;
        w.collision_time = s.stamp;
        w.robot_velocity = n.dot(s.com_velocity);
        w.person_velocity = -n.dot(p.velocity);
        return w;
      }
    }
    const Plan& plan = planner.plan(s);
    EXPECT_NE(plan.status, PlanStatus::InvalidInput) << plan.message;
    EXPECT_NE(plan.status, PlanStatus::SolverFailure) << plan.message;
    if (plan.collision_delay >= 0 && w.first_alarm < 0) w.first_alarm = s.stamp;
    w.run.push_back({s, plan});
    advance(s, plan, cfg);
    for (Person& p : people) p.position += cfg.mpc.tau * p.velocity;
  }
  return w;
}

Person person(std::uint32_t id, double x, double y, double vx, double vy) {
  Person p;
  p.id = id;
  p.position = Vec2(x, y);
  p.velocity = Vec2(vx, vy);
  p.radius = 0.5;
  return p;
}

// A wall of people walking at the robot: nowhere to go.
std::vector<Person> wall_of_people(double x, double speed) {
  std::vector<Person> out;
  for (int k = 0; k < 9; ++k) out.push_back(person(k, x, -4.0 + k * 1.0, -speed, 0.0));
  return out;
}

}  // namespace

TEST(Crowd, StandingPersonAheadIsAvoidedUnderEveryStrategy) {
  for (Strategy s : kAll) {
    Planner planner(config_for(s));
    const WorldResult w = walk(planner, {person(1, 3.0, 0.0, 0.0, 0.0)}, 15.0);
    EXPECT_FALSE(w.collided) << to_string(s) << " collided at t=" << w.collision_time;
    EXPECT_GE(w.min_clearance, -1e-6) << to_string(s);
  }
}

TEST(Crowd, NoCrowdNoAlarmEver) {
  for (Strategy s : kAll) {
    Planner planner(config_for(s));
    const WorldResult w = walk(planner, {}, 10.0);
    EXPECT_LT(w.first_alarm, 0) << to_string(s);
    for (const auto& r : w.run) {
      EXPECT_EQ(r.plan.collision_delay, -1);
      EXPECT_EQ(r.plan.status, PlanStatus::Walking) << to_string(s) << ": " << r.plan.message;
    }
  }
}

TEST(Crowd, UnavoidableCollisionEmergencyStopHaltsMitigationDelaysLonger) {
  Planner stop(config_for(Strategy::EmergencyStop));
  const WorldResult ws = walk(stop, wall_of_people(5.0, 1.0), 20.0);
  Planner mit(config_for(Strategy::Mitigation));
  const WorldResult wm = walk(mit, wall_of_people(5.0, 1.0), 20.0);
  ASSERT_TRUE(ws.collided);
  ASSERT_TRUE(wm.collided);
  // Passive safety: the alarm goes off, the robot follows its last safe plan
  // and comes to rest before it is hit (with fixed step timing it then steps
  // in place, so it may be swaying slowly at the contact).
  EXPECT_GE(ws.first_alarm, 0.0);
  double halted_at = -1;
  for (const auto& r : ws.run)
    if (r.plan.status == PlanStatus::EmergencyStop && r.state.com_velocity.norm() < 0.02 && halted_at < 0)
      halted_at = r.state.stamp;
  EXPECT_GE(halted_at, ws.first_alarm);
  EXPECT_LT(halted_at, ws.collision_time) << "the robot must halt before the collision";
  EXPECT_LT(std::abs(ws.robot_velocity), 0.1);
  // Mitigation walks away: later collision, robot moving away (<= 0).
  EXPECT_GT(wm.collision_time, ws.collision_time);
  EXPECT_LE(wm.robot_velocity, 0.0);
  bool mitigating = false;
  for (const auto& r : wm.run) mitigating |= r.plan.status == PlanStatus::CollisionMitigation;
  EXPECT_TRUE(mitigating);
  RecordProperty("emergency_collision_time", std::to_string(ws.collision_time));
  RecordProperty("mitigation_collision_time", std::to_string(wm.collision_time));
  RecordProperty("mitigation_robot_velocity", std::to_string(wm.robot_velocity));
}

// Hierarchies 4 and 5 may give up the robot's feasibility to avoid a
// collision; their plans then say so in the message. Hierarchy 3 keeps
// feasibility hard and never does.
TEST(Crowd, RelaxedPlansSayWhenTheyGiveUpFeasibility) {
  // The wall walks through the robot (no stop at a collision); the run ends
  // when the robot has fallen (its state is refused).
  auto relaxed_messages = [](Strategy st) {
    Planner planner(config_for(st));
    WalkGoal g;
    g.mode = GoalMode::Velocity;
    g.velocity = Vec2(0.5, 0.0);
    planner.set_goal(g);
    std::vector<Person> people = wall_of_people(5.0, 1.0);
    RobotState s = standing_state();
    int n = 0;
    for (int k = 0; k < 150; ++k) {
      CrowdObservation o;
      o.seq = k;
      o.stamp = s.stamp;
      o.people = people;
      planner.set_crowd(o);
      const Plan& p = planner.plan(s);
      if (p.status == PlanStatus::InvalidInput) break;
      n += p.message.find("feasibility relaxed") != std::string::npos;
      advance(s, p, planner.config());
      for (Person& q : people) q.position += planner.config().mpc.tau * q.velocity;
    }
    return n;
  };
  EXPECT_GT(relaxed_messages(Strategy::MitigationRelaxed), 0);
  EXPECT_GT(relaxed_messages(Strategy::CollisionFirst), 0);
  EXPECT_EQ(relaxed_messages(Strategy::Mitigation), 0);
}

TEST(Crowd, FieldOfViewExcludesPeopleBeyondDfov) {
  PlannerConfig c = config_for(Strategy::Mitigation);
  c.crowd.fov = 2.0;
  Planner near(c), none(c);
  WalkGoal g;
  g.mode = GoalMode::Velocity;
  g.velocity = Vec2(0.5, 0);
  near.set_goal(g);
  none.set_goal(g);
  CrowdObservation o;
  o.people = {person(1, 3.0, 0.2, -1.0, 0.0)};  // body 2.5 m away: outside a 2 m FoV
  near.set_crowd(o);
  const Plan a = near.plan(standing_state());
  const Plan b = none.plan(standing_state());
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) EXPECT_EQ(a.samples[i].jerk, b.samples[i].jerk);
  // The same person inside a 4 m FoV changes the plan.
  c.crowd.fov = 4.0;
  Planner wide(c);
  wide.set_goal(g);
  wide.set_crowd(o);
  const Plan w = wide.plan(standing_state());
  double diff = 0;
  for (std::size_t i = 0; i < w.samples.size(); ++i) diff += (w.samples[i].com - b.samples[i].com).norm();
  EXPECT_GT(diff, 1e-3);
}

TEST(Crowd, UncertaintyFromTheObservationOverridesTheConfig) {
  // A standing person slightly off the path: with D_p = 0.3 (observation) the
  // robot keeps at least 0.3 m more clearance than the bare radii.
  PlannerConfig c = config_for(Strategy::Mitigation);
  c.weights.comfort = 0.0;  // isolate the hard constraint
  Planner planner(c);
  WalkGoal g;
  g.mode = GoalMode::Velocity;
  g.velocity = Vec2(0.5, 0);
  planner.set_goal(g);
  std::vector<Person> people = {person(1, 3.0, 0.3, 0.0, 0.0)};
  RobotState s = standing_state();
  double min_gap = 1e9;
  for (int k = 0; k < 120; ++k) {
    CrowdObservation o;
    o.stamp = s.stamp;
    o.position_uncertainty = 0.3;
    o.velocity_uncertainty = 0.0;
    o.people = people;
    planner.set_crowd(o);
    const Plan& p = planner.plan(s);
    ASSERT_NE(p.status, PlanStatus::InvalidInput);
    min_gap = std::min(min_gap, (s.com - people[0].position).norm());
    advance(s, p, c);
  }
  EXPECT_GE(min_gap, 1.0 + 0.3 - 0.05);  // linearized constraint: small slack allowed
}

TEST(Crowd, LeavingOutPeopleOutOfReachChangesNoPlan) {
  // mpc.reach_speed prunes the rows of people who cannot be reached; the
  // pruning must be exact: the same plans as with every row kept.
  PlannerConfig pruned = config_for(Strategy::Mitigation), full = pruned;
  full.mpc.reach_speed = 0.0;
  std::vector<Person> people;
  for (int k = 0; k < 16; ++k)
    people.push_back(person(k, 2.0 + 0.6 * k, -4.0 + 0.5 * k, -0.5, 0.02 * (k % 5) - 0.04));
  Planner a(pruned), b(full);
  const WorldResult wa = walk(a, people, 6.0);
  const WorldResult wb = walk(b, people, 6.0);
  ASSERT_EQ(wa.run.size(), wb.run.size());
  for (std::size_t k = 0; k < wa.run.size(); ++k) {
    ASSERT_EQ(wa.run[k].plan.samples.size(), wb.run[k].plan.samples.size());
    for (std::size_t i = 0; i < wa.run[k].plan.samples.size(); ++i)
      ASSERT_LT((wa.run[k].plan.samples[i].com - wb.run[k].plan.samples[i].com).norm(), 1e-6) << "period " << k;
  }
}

// "Stop at the end" (x_N in T_Omega) in the first level of Hierarchy 3, as
// in Hierarchies 1, 4, 5: every plan of the mitigation strategy ends at
// rest, with people in view and without (the two-level reduction).
TEST(Crowd, MitigationPlansEndAtRest) {
  // With someone in view, every plan of Hierarchy 3 ends at rest (its stop);
  // with nobody in view the robot walks as in chapter 7, capturable at N
  // (7.54) and still moving there.
  const PlannerConfig cfg = config_for(Strategy::Mitigation);
  const std::vector<Person> people = {person(1, 4.0, 1.6, -0.5, 0.0), person(2, 6.0, -1.8, -0.5, 0.1)};
  Planner planner(cfg);
  const WorldResult w = walk(planner, people, 6.0);
  ASSERT_FALSE(w.collided);
  double speed = 0;
  int in_view = 0;
  for (const auto& r : w.run) {
    ASSERT_FALSE(r.plan.samples.empty());
    if (r.plan.status != PlanStatus::Walking && r.plan.status != PlanStatus::CollisionMitigation) continue;
    bool seen = false;
    for (const Person& p : people)
      seen |= (p.position + r.state.stamp * p.velocity - r.state.com).norm() <= cfg.crowd.fov;
    const auto& last = r.plan.samples.back();
    if (seen) {
      ++in_view;
      EXPECT_LT(last.com_velocity.norm(), 1e-6) << "t " << r.state.stamp;
      EXPECT_LT(last.com_acceleration.norm(), 1e-6) << "t " << r.state.stamp;
    }
    speed = std::max(speed, r.state.com_velocity.x());
  }
  EXPECT_GT(in_view, 10);
  EXPECT_GT(speed, 0.3) << "the robot still walks";
  // Nobody in view: the horizon ends walking.
  Planner alone(cfg);
  const WorldResult wa = walk(alone, {}, 4.0);
  EXPECT_GT(wa.run.back().plan.samples.back().com_velocity.norm(), 0.1);
  // terminal_rest: false keeps (7.54) only, people in view or not: the horizon ends walking.
  PlannerConfig c = config_for(Strategy::Mitigation);
  c.mpc.terminal_rest = false;
  Planner relaxed(c);
  const WorldResult wr = walk(relaxed, {person(1, 3.0, 1.6, 0.0, 0.0)}, 4.0);
  EXPECT_GT(wr.run.back().plan.samples.back().com_velocity.norm(), 0.1);
}

TEST(Crowd, EmergencyStopWithAnEscapeIsNoAlarm) {
  // A person crossing close ahead, fast: for a few periods the robot cannot
  // stop clear of them (Hierarchy 1 infeasible: it follows its last safe
  // plan), but the hierarchy of time could still avoid them, and they pass.
  // The alarm (collision_delay >= 0, definition 4) is dated by that
  // diagnostic, which keeps (7.54) without the rest state: with it, every
  // emergency stop would read as a predicted collision (false alarms).
  const struct {
    double x0, y0, vy;
  } crossings[] = {{1.0, 2.5, -1.2}, {1.3, 3.0, -1.4}};
  for (const auto& c : crossings) {
    Planner planner(config_for(Strategy::EmergencyStop));
    const WorldResult w = walk(planner, {person(1, c.x0, c.y0, 0.0, c.vy)}, 8.0);
    EXPECT_FALSE(w.collided) << c.x0 << " " << c.y0;
    int emergencies = 0, alarms = 0;
    for (const auto& r : w.run) {
      emergencies += r.plan.status == PlanStatus::EmergencyStop;
      alarms += r.plan.collision_delay >= 0;
    }
    EXPECT_GE(emergencies, 2) << c.x0 << " " << c.y0;
    EXPECT_EQ(alarms, 0) << c.x0 << " " << c.y0;
  }
}

namespace {

// What a published plan's samples are, whatever the strategy: the jerk
// model (7.4a) from sample to sample with the plan's own jerks, and the CoP
// of (7.2b). Returns the largest residual, relative to the size of the
// quantities compared (a jerk of 1e3 m/s^3 over a horizon moves metres).
double dynamics_residual(const Plan& p, const PlannerConfig& cfg) {
  const double tau = cfg.mpc.tau, w2 = cfg.robot.omega() * cfg.robot.omega();
  double worst = 0.0;
  auto rel = [](double a, double b) { return std::abs(a - b) / (1.0 + std::abs(b)); };
  for (std::size_t i = 0; i < p.samples.size(); ++i) {
    const PlanSample& q = p.samples[i];
    for (int a = 0; a < 2; ++a) worst = std::max(worst, rel(q.cop(a), q.com(a) - q.com_acceleration(a) / w2));
    if (i + 1 == p.samples.size()) break;
    const PlanSample& next = p.samples[i + 1];
    for (int a = 0; a < 2; ++a) {
      const AxisState x = integrate(AxisState(q.com(a), q.com_velocity(a), q.com_acceleration(a)), q.jerk(a), tau);
      worst = std::max({worst, rel(x(0), next.com(a)), rel(x(1), next.com_velocity(a)),
                        rel(x(2), next.com_acceleration(a))});
    }
  }
  return worst;
}

// The foot on the ground at time t among the plan's footsteps.
const Footstep* foot_at(const Plan& p, double t) {
  for (const Footstep& f : p.footsteps)
    if (t >= f.start_time - 1e-9 && t < f.start_time + f.duration - 1e-9) return &f;
  return nullptr;
}

// How far sample 1's CoP is outside the foot on the ground then (7.11a), m.
double cop_outside_foot(const Plan& p, const PlannerConfig& cfg) {
  const PlanSample& q = p.samples[1];
  const Footstep* f = foot_at(p, q.time);
  if (!f) return std::numeric_limits<double>::infinity();
  const double ct = std::cos(f->theta), st = std::sin(f->theta);
  const Vec2 d = q.cop - f->position;
  const double fx = ct * d.x() + st * d.y(), fy = -st * d.x() + ct * d.y();
  return std::max({std::abs(fx) - 0.5 * cfg.robot.foot_length, std::abs(fy) - 0.5 * cfg.robot.foot_width, 0.0});
}

// Smallest clearance at sample i of the plan to the people (constant
// velocity from now), beyond D = D_robot + D_person + safety margin, m.
double clearance_at(const Plan& p, int i, const std::vector<Person>& people, const PlannerConfig& cfg) {
  double worst = std::numeric_limits<double>::infinity();
  const double t = i * cfg.mpc.tau;
  for (const Person& q : people) {
    const Vec2 m = q.position + t * q.velocity;
    worst = std::min(worst, (p.samples[i].com - m).norm() -
                                (cfg.robot.robot_radius + q.radius + cfg.crowd.safety_margin));
  }
  return worst;
}

// What the plans of each strategy guarantee in the oncoming crowd below,
// beyond being finite (the observed extremes in brackets, over the 6
// episodes).
struct Guarantees {
  // Largest |jerk| per axis, m/s^3, and distance of a sample from the
  // current CoM, m: the robot's limits for Hierarchies 1 and 3 [90, 1.0];
  // Hierarchies 4 and 5 relax feasibility by design and their optimal
  // plans may leave every region late in the horizon, where only the last
  // level damps the jerks (Hierarchy 4 [2.7e3, 39]; Hierarchy 5 [1.6e8,
  // 2.3e3]): bounds that a numerical blow-up (jerks of 1e17) breaks.
  double max_jerk;
  double max_distance;
  // Sample 1's CoP outside the foot on the ground, m (7.11a): hard in
  // Hierarchies 1 and 3 [8e-11]; Hierarchy 4 shares level 1 between F_1 and
  // C_1 and gives up a few mm of it for a person [3.7e-3]; Hierarchy 5 puts
  // F_1 below every collision row (no bound).
  double cop_outside_foot;
  // Smallest clearance at sample 1 beyond D_robot + D_person + safety margin
  // when the robot is clear at sample 0, m: the collision rows of sample 1
  // are hard in Hierarchies 1 [7.6e-4] and 5 [-1e-15] (their disc contains
  // the linearized halfspace's violation); Hierarchies 3 [-0.032] and 4
  // [-0.025] may trade them (no bound).
  double min_clearance_1;
};

Guarantees guarantees_of(Strategy s) {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  constexpr double kHard = 1e-6;  // m: a hard row's round-off
  switch (s) {
    case Strategy::EmergencyStop:
    case Strategy::DeferrableStop: return {1e3, 2.0, kHard, -kHard};
    case Strategy::Mitigation: return {1e3, 2.0, kHard, -kNone};
    case Strategy::MitigationRelaxed: return {1e4, 1e2, 1e-2, -kNone};
    case Strategy::CollisionFirst: return {1e9, 1e4, kNone, -kHard};
  }
  return {};
}

// The benchmark's closed loop (bench/planner): 20 s episodes of a 16-person
// oncoming crowd, the people walking through the robot (no stop at a
// collision), under every strategy. Every period's solve must converge
// within the solver's limits, and every plan must be finite and physical:
// samples[0] the state answered (a plan solved this period), the samples
// consistent with their jerks (7.4a) and their CoP (7.2b), and the
// strategy's guarantees above.
// (A Hierarchy 4 period of the sixth episode is the case of
// tests/solver/test_dense_qr.cpp: with a pivoted QR that is not
// rank-revealing it takes a step of 9e15, cycles to the change limit and
// gives a plan of jerks ~1e17.)
TEST(Crowd, EveryPeriodOfSixteenPeopleConvergesUnderEveryStrategy) {
  constexpr double kRoundOff = 1e-9;  // relative residual of the model's identities [1.9e-12]
  for (const Strategy strategy : kAll) {
    // Every solve to its end: no period budget (it is tested in test_limits.cpp).
    PlannerConfig unbudgeted = config_for(strategy);
    unbudgeted.period_budget = PeriodBudget{0, 0};
    Planner planner(unbudgeted);
    const PlannerConfig& cfg = planner.config();  // stays valid across reset()
    const Guarantees bound = guarantees_of(strategy);
    WalkGoal g;
    g.mode = GoalMode::Velocity;
    g.velocity = Vec2(0.5, 0.0);
    int periods = 0, solved = 0;
    for (int episode = 0; episode < 6; ++episode) {
      planner.reset();
      planner.set_goal(g);
      RobotState s = standing_state();
      std::vector<Person> people = oncoming_crowd(16, 1 + episode);
      for (int k = 0; k < 200; ++k, ++periods) {
        CrowdObservation o;
        o.seq = k;
        o.stamp = s.stamp;
        o.people = people;
        ASSERT_EQ(planner.set_crowd(o), "");
        const Plan& p = planner.plan(s);
        const std::string where = to_string(strategy) + std::string(", episode ") + std::to_string(episode) +
                                  ", period " + std::to_string(k) + ": " + p.message;
        ASSERT_NE(p.status, PlanStatus::SolverFailure) << where;
        ASSERT_LT(p.stats.iterations_max, static_cast<std::uint32_t>(cfg.solver.max_iterations)) << where;
        ASSERT_LT(p.stats.active_set_changes_max, static_cast<std::uint32_t>(cfg.solver.max_active_set_changes))
            << where;
        // A relaxed robot may fall (its state leaves the robot's region): the
        // planner refuses that state, and the run ends there (section 8.2).
        const bool relaxed = strategy == Strategy::MitigationRelaxed || strategy == Strategy::CollisionFirst;
        if (relaxed && p.status == PlanStatus::InvalidInput) break;
        ASSERT_NE(p.status, PlanStatus::InvalidInput) << where;
        ASSERT_GE(p.samples.size(), 2u) << where;
        for (const PlanSample& q : p.samples) {
          ASSERT_TRUE(q.com.allFinite() && q.com_velocity.allFinite() && q.jerk.allFinite()) << where;
          ASSERT_LT(q.jerk.cwiseAbs().maxCoeff(), bound.max_jerk) << where << " (jerk, m/s^3)";
          ASSERT_LT((q.com - s.com).norm(), bound.max_distance) << where << " (m from the current CoM)";
        }
        ASSERT_LT(dynamics_residual(p, cfg), kRoundOff) << where;
        if (p.status == PlanStatus::EmergencyStop) {
          ASSERT_FALSE(relaxed) << where << " (Hierarchies 4 and 5 publish their plan)";
        } else {
          ++solved;
          const PlanSample& q = p.samples[0];
          ASSERT_LT((q.com - s.com).norm(), kRoundOff) << where;
          ASSERT_LT((q.com_velocity - s.com_velocity).norm(), kRoundOff) << where;
          ASSERT_LT((q.com_acceleration - s.com_acceleration).norm(), kRoundOff) << where;
          ASSERT_LE(cop_outside_foot(p, cfg), bound.cop_outside_foot) << where;
          if (clearance_at(p, 0, people, cfg) >= 0.0) {
            ASSERT_GE(clearance_at(p, 1, people, cfg), bound.min_clearance_1) << where;
          }
        }
        advance(s, p, cfg);
        for (Person& q : people) q.position += cfg.mpc.tau * q.velocity;
      }
    }
    EXPECT_GT(periods, 600) << to_string(strategy);
    EXPECT_GT(solved, 600) << to_string(strategy);
  }
}

// Jerk bounds (7.58h) are simple bounds of the first level, which every
// hierarchy keeps hard: with mpc.max_jerk set, no published jerk exceeds
// it, even in the hierarchies that relax the robot's feasibility.
TEST(Crowd, ConfiguredJerkBoundHoldsUnderTheRelaxedStrategies) {
  for (const Strategy strategy : {Strategy::MitigationRelaxed, Strategy::CollisionFirst}) {
    PlannerConfig c = config_for(strategy);
    c.mpc.max_jerk = 50.0;
    Planner planner(c);
    planner.set_goal(velocity_goal(0.5));
    RobotState s = standing_state();
    std::vector<Person> people = oncoming_crowd(16, 1);
    double worst = 0.0;
    int plans = 0;
    for (int k = 0; k < 200; ++k) {
      CrowdObservation o;
      o.stamp = s.stamp;
      o.people = people;
      ASSERT_EQ(planner.set_crowd(o), "");
      const Plan& p = planner.plan(s);
      if (p.status == PlanStatus::InvalidInput) break;
      ++plans;
      for (const PlanSample& q : p.samples) worst = std::max(worst, q.jerk.cwiseAbs().maxCoeff());
      advance(s, p, c);
      for (Person& q : people) q.position += c.mpc.tau * q.velocity;
    }
    std::printf("%s: jerk bound %g, largest jerk %.9g over %d plans\n", to_string(strategy), c.mpc.max_jerk, worst, plans);
    EXPECT_GT(plans, 50) << to_string(strategy);
    EXPECT_LE(worst, c.mpc.max_jerk * (1.0 + 1e-9)) << to_string(strategy);
  }
}

}  // namespace
