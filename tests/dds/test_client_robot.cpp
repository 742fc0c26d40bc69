// The client's robot helpers (safewalk/client/robot.hpp), no DDS: plan
// accessors on empty plans, the next state's support fields (walking, step
// end, settling, holding), checked against the simulator's own states over a
// whole walk that starts, walks and settles, and the settle pitfall with the
// real planner in the loop (a robot that does not echo the extended duration
// is refused, one that uses next_support() is not).
#include "safewalk/client/convert.hpp"
#include "safewalk/client/robot.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/plant.hpp"
#include "safewalk/sim/scenario.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace client = safewalk::client;
namespace planner = safewalk::planner;
namespace sim = safewalk::sim;

namespace {

constexpr double kTau = 0.1;      // s, the shipped config's period
constexpr double kStep = 0.8;     // s, its step duration
constexpr double kExact = 1e-9;   // s, m: values the helper and the simulator compute alike

planner::PlannerConfig shipped_config() {
  return planner::load_config(std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml");
}

planner::Footstep foot(double x, double y, planner::Side side, double start, double duration) {
  planner::Footstep f;
  f.position = {x, y};
  f.side = side;
  f.start_time = start;
  f.duration = duration;
  return f;
}

// A wire plan answering `state` with the given footsteps and `samples` samples.
safewalk::WalkPlan wire_plan(const planner::RobotState& state, const std::vector<planner::Footstep>& footsteps,
                             std::size_t samples, planner::PlanStatus status = planner::PlanStatus::Walking) {
  planner::Plan p;
  p.state_seq = state.seq;
  p.stamp = state.stamp;
  p.status = status;
  p.tau = kTau;
  p.samples.resize(samples);
  p.footsteps = footsteps;
  return client::to_wire(p, "robot", 1);
}

planner::RobotState standing(double step_elapsed) {
  planner::RobotState s;
  s.seq = 7;
  s.stamp = 0.7;
  s.com = {0.0, 0.05};
  s.support = foot(0.0, 0.05, planner::Side::Left, s.stamp - step_elapsed, kStep);
  s.step_elapsed = step_elapsed;
  return s;
}

// ---- plan accessors ----------------------------------------------------------

TEST(client_robot, an_empty_plan_has_no_first_sample) {
  const planner::RobotState s = standing(0.0);
  const safewalk::WalkPlan refused = wire_plan(s, {}, 0, planner::PlanStatus::InvalidInput);
  EXPECT_FALSE(client::has_samples(refused));
  EXPECT_EQ(client::first_sample(refused), nullptr);

  const safewalk::WalkPlan walking = wire_plan(s, {s.support}, 17);
  ASSERT_TRUE(client::has_samples(walking));
  ASSERT_NE(client::first_sample(walking), nullptr);
  EXPECT_EQ(client::first_sample(walking), &walking.samples()[0]);
}

// ---- support fields ----------------------------------------------------------

TEST(client_robot, mid_step_keeps_the_foot_and_counts_the_time) {
  const planner::RobotState s = standing(0.3);
  const planner::Footstep next = foot(0.3, -0.05, planner::Side::Right, 1.2, kStep);
  const client::Support n = client::next_support(client::to_wire(s, "robot"), wire_plan(s, {s.support, next}, 17), kTau);
  EXPECT_EQ(n.event, client::FootEvent::Kept);
  EXPECT_EQ(n.foot.side, planner::Side::Left);
  EXPECT_NEAR(n.step_elapsed, 0.4, kExact);
  EXPECT_NEAR(n.foot.duration, kStep, kExact);
}

TEST(client_robot, a_step_that_ends_switches_to_the_next_footstep) {
  const planner::RobotState s = standing(0.7);
  const planner::Footstep next = foot(0.3, -0.05, planner::Side::Right, 0.8, kStep);
  const client::Support n = client::next_support(client::to_wire(s, "robot"), wire_plan(s, {s.support, next}, 17), kTau);
  EXPECT_EQ(n.event, client::FootEvent::Switched);
  EXPECT_EQ(n.foot.side, planner::Side::Right);
  EXPECT_NEAR(n.foot.position.x(), 0.3, kExact);
  EXPECT_NEAR(n.step_elapsed, 0.0, kExact);
  EXPECT_NEAR(n.foot.start_time, s.stamp + kTau, kExact);
}

// The settle echo: the plan extends footsteps[0].duration past the step; the
// next state carries that duration, so the time left on the foot does not run out.
TEST(client_robot, settling_echoes_the_extended_duration) {
  const planner::RobotState s = standing(0.7);
  planner::Footstep held = s.support;
  held.duration = s.step_elapsed + kStep;  // what a standing or settling plan says (1.5 s)
  const safewalk::WalkPlan plan = wire_plan(s, {held}, 17, planner::PlanStatus::Stopping);
  const safewalk::RobotState next = client::next_state(client::to_wire(s, "robot"), plan, kTau, {}, {}, {});
  EXPECT_NEAR(next.support().duration(), 1.5, kExact);  // not the 0.8 s of the state
  EXPECT_NEAR(next.step_elapsed(), 0.8, kExact);
  EXPECT_EQ(next.support().side(), safewalk::SIDE_LEFT);
  EXPECT_EQ(next.seq(), s.seq + 1);
  EXPECT_NEAR(next.stamp(), s.stamp + kTau, kExact);
  EXPECT_EQ(next.robot_id(), "robot");
  EXPECT_GE(next.support().duration() - next.step_elapsed(), kTau);  // what the planner requires
}

TEST(client_robot, a_plan_without_footsteps_holds_the_time_left) {
  const planner::RobotState s = standing(0.75);
  const client::Support n = client::next_support(client::to_wire(s, "robot"),
                                                 wire_plan(s, {}, 0, planner::PlanStatus::InvalidInput), kTau);
  EXPECT_EQ(n.event, client::FootEvent::Held);
  EXPECT_NEAR(n.step_elapsed, 0.85, kExact);
  EXPECT_NEAR(n.foot.duration - n.step_elapsed, s.support.duration - s.step_elapsed, kExact);
}

TEST(client_robot, a_step_end_without_next_footstep_is_an_overrun) {
  const planner::RobotState s = standing(0.7);
  const client::Support n = client::next_support(client::to_wire(s, "robot"), wire_plan(s, {s.support}, 17), kTau);
  EXPECT_EQ(n.event, client::FootEvent::Overrun);
  EXPECT_EQ(n.foot.side, planner::Side::Left);
  // Still on the foot for one more period: a state the planner accepts.
  EXPECT_NEAR(n.foot.duration - n.step_elapsed, kTau, kExact);
}

// ---- against the simulator ---------------------------------------------------

// Forwards to the planner in process and keeps every state sent and plan answered.
class RecordingDriver final : public sim::PlanDriver {
 public:
  explicit RecordingDriver(planner::Planner& p) : inner_(p) {}
  void send_goal(const planner::WalkGoal& goal) override { inner_.send_goal(goal); }
  void send_crowd(const planner::CrowdObservation& crowd) override { inner_.send_crowd(crowd); }
  sim::PlanReply request_plan(const planner::RobotState& state) override {
    sim::PlanReply reply = inner_.request_plan(state);
    states.push_back(client::to_wire(state, "robot"));
    plans.push_back(client::to_wire(*reply.plan, "robot", states.size()));
    return reply;
  }
  std::string name() const override { return "recording"; }
  std::vector<safewalk::RobotState> states;
  std::vector<safewalk::WalkPlan> plans;

 private:
  sim::InProcessDriver inner_;
};

// The simulator walks 1 m to a position goal, stops, settles and stands:
// every state it sends is what next_support() makes of the previous state
// and its plan.
TEST(client_robot, next_support_is_what_the_simulator_does) {
  const sim::Scenario scenario = sim::parse_scenario(R"(
name: walk_and_settle
duration: 9.0
robot:
  com: [0.0, 0.05]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: position
  position: [1.0, 0.0]
  max_speed: 0.5
)", "test");
  const planner::PlannerConfig config = shipped_config();
  ASSERT_NEAR(config.mpc.tau, kTau, kExact);
  sim::World world(scenario, config);
  planner::Planner planner(config, world.map());
  RecordingDriver driver(planner);
  const sim::RunResult result = world.run(driver);
  ASSERT_EQ(result.outcome, sim::RunResult::Outcome::Completed) << result.failure_detail;
  ASSERT_GT(driver.states.size(), 80u);

  int switched = 0, settled = 0;
  for (std::size_t k = 0; k + 1 < driver.states.size(); ++k) {
    const safewalk::RobotState& now = driver.states[k];
    const safewalk::RobotState& sent = driver.states[k + 1];
    const client::Support n = client::next_support(now, driver.plans[k], kTau);
    SCOPED_TRACE("state " + std::to_string(k + 1));
    EXPECT_EQ(static_cast<int>(n.foot.side), static_cast<int>(sent.support().side()));
    EXPECT_NEAR(n.foot.position.x(), sent.support().position().x(), kExact);
    EXPECT_NEAR(n.foot.position.y(), sent.support().position().y(), kExact);
    EXPECT_NEAR(n.foot.theta, sent.support().theta(), kExact);
    EXPECT_NEAR(n.foot.duration, sent.support().duration(), kExact);
    EXPECT_NEAR(n.foot.start_time, sent.support().start_time(), kExact);
    EXPECT_NEAR(n.step_elapsed, sent.step_elapsed(), kExact);
    switched += n.event == client::FootEvent::Switched;
    settled += n.foot.duration > kStep + kExact;
  }
  // The walk took steps and held its foot longer than a step (settling, standing).
  EXPECT_GE(switched, 2);
  EXPECT_GE(settled, 10);
}

// ---- the settle pitfall with the planner in the loop -------------------------

// A robot driving the planner itself: applies each plan's first jerk for tau
// (exact integration) and builds its next support with next_support(), or,
// `echo_duration` false, with the plan's schedule but its own 0.8 s steps.
// Returns how many plans were PLAN_INVALID_INPUT.
int refused_plans(bool echo_duration) {
  const planner::PlannerConfig config = shipped_config();
  planner::Planner p(config);
  planner::WalkGoal goal;
  goal.seq = 1;
  goal.mode = planner::GoalMode::Position;
  goal.position = {0.6, 0.0};
  goal.max_speed = 0.5;
  EXPECT_EQ(p.set_goal(goal), "");
  planner::RobotState s;
  s.com = {0.0, 0.05};
  s.support = foot(0.0, 0.05, planner::Side::Left, 0.0, kStep);
  sim::ComState x;
  x.position = s.com;
  int refused = 0;
  constexpr int kPeriods = 80;  // 8 s: walk 0.6 m, stop, settle, stand
  for (int k = 0; k < kPeriods; ++k) {
    const planner::Plan& plan = p.plan(s);
    if (plan.status == planner::PlanStatus::InvalidInput) ++refused;
    const planner::Vec2 jerk = plan.samples.empty() ? planner::Vec2::Zero() : plan.samples[0].jerk;
    client::Support n = client::next_support(s.support, s.step_elapsed, s.stamp, plan.footsteps, kTau);
    if (!echo_duration && n.event != client::FootEvent::Switched) n.foot.duration = kStep;
    x = sim::integrate_jerk(x, jerk, kTau);
    s.seq += 1;
    s.stamp += kTau;
    s.com = x.position;
    s.com_velocity = x.velocity;
    s.com_acceleration = x.acceleration;
    s.support = n.foot;
    s.step_elapsed = n.step_elapsed;
  }
  return refused;
}

TEST(client_robot, a_robot_using_next_support_is_never_refused) { EXPECT_EQ(refused_plans(true), 0); }

TEST(client_robot, a_robot_that_forgets_the_settle_echo_is_refused) { EXPECT_GT(refused_plans(false), 0); }

}  // namespace
