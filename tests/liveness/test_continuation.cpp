// The planner's stopping continuations (Plan::stop_samples), followed open
// loop from their start by an independent integration of the jerks and
// checked with the simulator's constraint checks (safewalk::sim, from the
// equations): every plan of a walk either ends at rest itself or carries a
// continuation that starts at its samples[1], keeps the CoP in the support
// foot and the CoM in its region at every sample, places every step by
// (7.11c), and ends at rest with the capture point in the last foot.
#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/constraints.hpp"
#include "safewalk/sim/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace safewalk;
using planner::Plan;
using planner::RobotState;
using planner::Vec2;

namespace {

constexpr double kTol = 1e-6;        // m: the plans satisfy the rows at solver precision
constexpr double kRest = 1e-3;       // m/s, m/s^2: at rest
constexpr double kMatch = 1e-9;      // the continuation starts exactly at samples[1]

planner::PlannerConfig config(planner::Strategy s) {
  planner::PlannerConfig c = planner::load_config(std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml");
  c.strategy = s;
  return c;
}

sim::ComState com_of(const planner::PlanSample& s) { return {s.com, s.com_velocity, s.com_acceleration}; }

// Follows `samples`/`footsteps` from `start` (on `support`, `elapsed` s into
// it) with the sim's plant, checking every state; returns the last state.
struct Followed {
  sim::ComState com;
  planner::Footstep support;
  int checked = 0;
};
Followed follow(const planner::PlannerConfig& cfg, const std::vector<planner::PlanSample>& samples,
                const std::vector<planner::Footstep>& footsteps, double elapsed, const std::string& what) {
  const planner::RobotParams& robot = cfg.robot;
  const double omega = robot.omega();
  sim::RobotPlant plant(com_of(samples.front()), footsteps.front(), elapsed, samples.front().time);
  plant.set_step_duration(footsteps.front().duration);
  std::size_t foot = 0;
  Followed out;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const auto cop = sim::check_cop_in_support(robot, plant.support(), sim::centre_of_pressure(plant.com(), omega), kTol);
    EXPECT_TRUE(cop.satisfied) << what << " sample " << i << ": " << cop.detail;
    const auto region = sim::check_com_in_region(robot, plant.support(), plant.com().position, kTol);
    EXPECT_TRUE(region.satisfied) << what << " sample " << i << ": " << region.detail;
    const planner::Footstep* next = foot + 1 < footsteps.size() ? &footsteps[foot + 1] : nullptr;
    if (plant.advance(samples[i].jerk, cfg.mpc.tau, next) == sim::FootEvent::Switched) {
      ++foot;
      plant.set_step_duration(footsteps[foot].duration);
      const auto step = sim::check_step_placement(robot, plant.previous_support(), plant.support(), kTol);
      EXPECT_TRUE(step.satisfied) << what << " step to footstep " << foot << ": " << step.detail;
    }
    ++out.checked;
  }
  out.com = plant.com();
  out.support = plant.support();
  EXPECT_LE((plant.com().position - samples.back().com).norm(), 1e-6) << what << ": the jerks do not give the samples";
  // The simulator applies the last sample's jerk too (then stands), and a
  // server restarted then plans from the state the robot sends (its step
  // may end exactly there): it must accept it.
  plant.advance(samples.back().jerk, cfg.mpc.tau, foot + 1 < footsteps.size() ? &footsteps[foot + 1] : nullptr);
  RobotState end;
  end.stamp = samples.back().time + cfg.mpc.tau;
  end.com = plant.com().position;
  end.com_velocity = plant.com().velocity;
  end.com_acceleration = plant.com().acceleration;
  end.support = plant.support();
  end.step_elapsed = plant.step_elapsed();
  planner::Planner restarted(cfg);
  const Plan& answer = restarted.plan(end);
  EXPECT_NE(answer.status, planner::PlanStatus::InvalidInput) << what << ": the state at the end is refused: " << answer.message;
  return out;
}

void expect_rest(const planner::PlannerConfig& cfg, const Followed& f, const std::string& what) {
  EXPECT_LE(f.com.velocity.norm(), kRest) << what;
  EXPECT_LE(f.com.acceleration.norm(), kRest) << what;
  const auto cp = sim::check_cop_in_support(cfg.robot, f.support, sim::capture_point(f.com, cfg.robot.omega()), kTol);
  EXPECT_TRUE(cp.satisfied) << what << ": capture point " << cp.detail;
}

// Walks `periods` periods (the robot follows each plan's first jerk) with
// the goal and crowd given; checks every plan's way to rest. Returns how
// many plans carried a continuation.
int walk_and_check(planner::Strategy strategy, const planner::WalkGoal& goal,
                   const planner::CrowdObservation& crowd, int periods) {
  const planner::PlannerConfig cfg = config(strategy);
  planner::Planner planner(cfg);
  EXPECT_EQ(planner.set_goal(goal), "");
  if (!crowd.people.empty()) {
    EXPECT_EQ(planner.set_crowd(crowd), "");
  }
  RobotState s;
  s.support.position = Vec2(0.0, 0.05);
  s.support.duration = 0.8;
  int continuations = 0;
  for (int k = 0; k < periods; ++k) {
    const Plan& plan = planner.plan(s);
    const std::string what = std::string(planner::to_string(strategy)) + " plan " + std::to_string(k) + " (" +
                             planner::to_string(plan.status) + ")";
    EXPECT_GE(plan.samples.size(), 2u) << what << ": " << plan.message;
    if (plan.samples.size() < 2) return continuations;
    if (plan.stop_samples.empty()) {
      EXPECT_EQ(plan.message.find("no stopping continuation"), std::string::npos) << what << ": " << plan.message;
      expect_rest(cfg, follow(cfg, plan.samples, plan.footsteps, s.step_elapsed, what), what + " ends at rest");
    } else {
      ++continuations;
      EXPECT_LE((plan.stop_samples.front().com - plan.samples[1].com).norm(), kMatch) << what;
      EXPECT_LE((plan.stop_samples.front().com_velocity - plan.samples[1].com_velocity).norm(), kMatch) << what;
      EXPECT_NEAR(plan.stop_samples.front().time, plan.samples[1].time, kMatch) << what;
      const planner::Footstep& f0 = plan.stop_footsteps.front();
      const double elapsed = plan.samples[1].time - f0.start_time;
      expect_rest(cfg, follow(cfg, plan.stop_samples, plan.stop_footsteps, elapsed, what + " continuation"),
                  what + " continuation ends at rest");
    }
    // The robot follows the main plan's first jerk (the server's next state).
    sim::RobotPlant plant({s.com, s.com_velocity, s.com_acceleration}, s.support, s.step_elapsed, s.stamp);
    plant.set_step_duration(plan.footsteps.front().duration);
    plant.advance(plan.samples.front().jerk, cfg.mpc.tau, plan.footsteps.size() > 1 ? &plan.footsteps[1] : nullptr);
    s.seq += 1;
    s.stamp += cfg.mpc.tau;
    s.com = plant.com().position;
    s.com_velocity = plant.com().velocity;
    s.com_acceleration = plant.com().acceleration;
    s.support = plant.support();
    s.step_elapsed = plant.step_elapsed();
  }
  return continuations;
}

planner::WalkGoal velocity(double vx) {
  planner::WalkGoal g;
  g.seq = 1;
  g.mode = planner::GoalMode::Velocity;
  g.velocity = Vec2(vx, 0.0);
  return g;
}

}  // namespace

TEST(StoppingContinuation, EveryPlanOfAWalkWithNobodyInViewCanBeFollowedToRest) {
  // Nobody in view: the plain hierarchy has no rest at its end, so every
  // walking plan carries a continuation.
  for (const double v : {0.3, 0.5}) {
    const int n = walk_and_check(planner::Strategy::Mitigation, velocity(v), {}, 60);
    EXPECT_GE(n, 50) << v << " m/s: the walking plans carry continuations";
  }
}

TEST(StoppingContinuation, PlansAmongPeopleEndAtRestOrCarryOne) {
  // People in view: Hierarchies 1 and 3 end at rest by their first level;
  // 4 and 5 may give up the rest state, and then carry a continuation.
  planner::CrowdObservation crowd;
  crowd.seq = 1;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(2.0, 6.0), y(-2.0, 2.0);
  for (std::uint32_t i = 0; i < 6; ++i) {
    planner::Person p;
    p.id = i;
    p.position = Vec2(x(rng), y(rng));
    p.velocity = Vec2(-0.3, 0.0);
    p.radius = 0.3;
    crowd.people.push_back(p);
  }
  for (const auto s : {planner::Strategy::Mitigation, planner::Strategy::EmergencyStop,
                       planner::Strategy::MitigationRelaxed})
    walk_and_check(s, velocity(0.4), crowd, 30);
}
