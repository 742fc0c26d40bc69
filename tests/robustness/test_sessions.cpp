// The robot's sessions on the real safewalk-server (child processes, private
// domains): a robot that goes silent or restarts is forgotten, and its new
// session plans exactly as a fresh server does; a stale crowd stops the
// robot and says so; a second writer of the robot's states is refused and
// reported.
#include "robot.hpp"

#include <gtest/gtest.h>

#include <thread>

using namespace std::chrono_literals;
using namespace safewalk::test;

namespace {

constexpr const char* kRobot = "robot";

// Plans of two servers for the same inputs are the same, sample by sample.
void expect_same_plan(const safewalk::WalkPlan& a, const safewalk::WalkPlan& b) {
  EXPECT_EQ(a.state_seq(), b.state_seq());
  EXPECT_EQ(a.status(), b.status()) << a.message() << " | " << b.message();
  EXPECT_EQ(a.message(), b.message());
  EXPECT_EQ(a.goal_seq(), b.goal_seq());
  EXPECT_EQ(a.goal_fate(), b.goal_fate());
  EXPECT_EQ(a.collision_delay(), b.collision_delay());
  ASSERT_EQ(a.samples().size(), b.samples().size());
  for (std::size_t i = 0; i < a.samples().size(); ++i) {
    const auto &p = a.samples()[i], &q = b.samples()[i];
    EXPECT_EQ(p.time(), q.time()) << "sample " << i;
    EXPECT_EQ(p.com().x(), q.com().x()) << "sample " << i;
    EXPECT_EQ(p.com().y(), q.com().y()) << "sample " << i;
    EXPECT_EQ(p.com_velocity().x(), q.com_velocity().x()) << "sample " << i;
    EXPECT_EQ(p.com_velocity().y(), q.com_velocity().y()) << "sample " << i;
    EXPECT_EQ(p.com_acceleration().x(), q.com_acceleration().x()) << "sample " << i;
    EXPECT_EQ(p.com_acceleration().y(), q.com_acceleration().y()) << "sample " << i;
    EXPECT_EQ(p.cop().x(), q.cop().x()) << "sample " << i;
    EXPECT_EQ(p.cop().y(), q.cop().y()) << "sample " << i;
    EXPECT_EQ(p.jerk().x(), q.jerk().x()) << "sample " << i;
    EXPECT_EQ(p.jerk().y(), q.jerk().y()) << "sample " << i;
  }
  ASSERT_EQ(a.footsteps().size(), b.footsteps().size());
  for (std::size_t i = 0; i < a.footsteps().size(); ++i) {
    EXPECT_EQ(a.footsteps()[i].position().x(), b.footsteps()[i].position().x());
    EXPECT_EQ(a.footsteps()[i].position().y(), b.footsteps()[i].position().y());
    EXPECT_EQ(a.footsteps()[i].duration(), b.footsteps()[i].duration());
  }
}

// The next state of a robot that follows `plan` exactly (its sample 1).
safewalk::RobotState follow(const safewalk::RobotState& s, const safewalk::WalkPlan& plan) {
  safewalk::RobotState n = s;
  n.seq(s.seq() + 1);
  n.stamp(s.stamp() + plan.tau());
  if (plan.samples().size() > 1) {
    const auto& x = plan.samples()[1];
    n.com(x.com());
    n.com_velocity(x.com_velocity());
    n.com_acceleration(x.com_acceleration());
  }
  n.step_elapsed(s.step_elapsed() + plan.tau());
  if (!plan.footsteps().empty()) n.support().duration(plan.footsteps()[0].duration());
  if (n.step_elapsed() >= n.support().duration() - 1e-9 && plan.footsteps().size() > 1) {
    n.support(plan.footsteps()[1]);
    n.step_elapsed(0.0);
  }
  return n;
}

// A session of `steps` lockstep periods from the standing state with seq
// 1: the first state before any goal (PLAN_NO_GOAL when no goal is
// inherited), then `goal`, and a crowd before every state; the plans.
std::vector<safewalk::WalkPlan> session(Robot& robot, const safewalk::WalkGoal& goal, int steps) {
  std::vector<safewalk::WalkPlan> plans;
  safewalk::RobotState s = state_at(robot.robot_id, 1);
  for (int k = 0; k < steps; ++k) {
    if (k == 1) robot.goal(goal);
    robot.crowd(two_people(robot.robot_id, s.seq(), s.stamp()));
    auto plan = robot.plan_for(s);
    if (!plan) {
      ADD_FAILURE() << "no plan for state " << s.seq();
      break;
    }
    plans.push_back(*plan);
    s = follow(s, *plan);
  }
  return plans;
}

safewalk::WalkGoal goal_of(const std::string& robot, std::uint64_t seq, double vx) {
  return velocity_goal(robot, seq, vx);
}

}  // namespace

// A robot silent for --robot-timeout is forgotten (warm start, last plan,
// goal, crowd); a robot whose seq goes back starts a new session at once.
// Each new session's plans equal those of a fresh server for the same inputs.
TEST(robustness_sessions, SilentOrRestartedRobotIsForgottenAndANewSessionPlansAsAFreshServer) {
  constexpr int kSteps = 12;
  const int domain = private_domain_id(0);
  auto server = start_server(domain, kRobot, {"--robot-timeout", "0.5", "--stats-period", "0"});
  // Two fresh servers, for the second and third sessions.
  const int fresh_domain[2] = {private_domain_id(1), private_domain_id(2)};
  std::unique_ptr<ChildProcess> fresh_server[2];
  std::unique_ptr<Robot> fresh[2];
  for (int i = 0; i < 2; ++i) {
    fresh_server[i] = start_server(fresh_domain[i], kRobot, {"--stats-period", "0"});
    fresh[i] = std::make_unique<Robot>(fresh_domain[i], kRobot);
  }
  Robot robot(domain, kRobot);
  ASSERT_TRUE(robot.matched()) << server->stderr_text();
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(fresh[i]->matched()) << fresh_server[i]->stderr_text();

  // The robot's first run: walking at 0.4 m/s among two people.
  const auto first = session(robot, goal_of(kRobot, 1, 0.4), kSteps);
  ASSERT_EQ(first.size(), static_cast<std::size_t>(kSteps));
  EXPECT_EQ(first[0].status(), safewalk::PLAN_NO_GOAL);
  EXPECT_NE(first.back().status(), safewalk::PLAN_NO_GOAL);

  // Silence: the session ends.
  std::this_thread::sleep_for(1s);
  EXPECT_NE(server->stderr_text().find("safewalk-server: robot 'robot' silent for "), std::string::npos)
      << server->stderr_text();

  // Its second run: seq and stamps from 1 again, a slower goal. The third at
  // once after it: no silence, seq back to 1 (a robot restarted at once).
  const auto second = session(robot, goal_of(kRobot, 2, 0.2), kSteps);
  const auto third = session(robot, goal_of(kRobot, 3, 0.3), kSteps);
  const std::string err = server->stderr_text();
  EXPECT_NE(err.find("safewalk-server: robot 'robot' restarted (seq 1 after 12, stamp 0.1 after 1.2)"),
            std::string::npos)
      << err;
  EXPECT_EQ(count_lines_starting(err, "safewalk-server: robot 'robot' silent for "), 1) << err;

  const std::vector<safewalk::WalkPlan>* sessions[2] = {&second, &third};
  const double speeds[2] = {0.2, 0.3};
  for (int i = 0; i < 2; ++i) {
    const auto expected = session(*fresh[i], goal_of(kRobot, 2 + i, speeds[i]), kSteps);
    const auto& got = *sessions[i];
    ASSERT_EQ(got.size(), expected.size());
    EXPECT_EQ(got[0].status(), safewalk::PLAN_NO_GOAL) << "the old goal steered the new session";
    for (std::size_t k = 0; k < got.size(); ++k) {
      SCOPED_TRACE("session " + std::to_string(2 + i) + ", period " + std::to_string(k));
      expect_same_plan(got[k], expected[k]);
    }
  }
}

// --keep-goal: the goal in force outlives the session.
TEST(robustness_sessions, KeepGoalKeepsTheGoalAcrossSessions) {
  const int domain = private_domain_id(0);
  auto server = start_server(domain, kRobot, {"--robot-timeout", "0.5", "--keep-goal", "--stats-period", "0"});
  Robot robot(domain, kRobot);
  ASSERT_TRUE(robot.matched()) << server->stderr_text();
  robot.goal(goal_of(kRobot, 1, 0.3));
  auto plan = robot.plan_for(state_at(kRobot, 1));
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->status(), safewalk::PLAN_WALKING) << plan->message();
  std::this_thread::sleep_for(1s);
  EXPECT_NE(server->stderr_text().find("goal kept (--keep-goal)"), std::string::npos) << server->stderr_text();
  plan = robot.plan_for(state_at(kRobot, 1));
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->status(), safewalk::PLAN_WALKING) << plan->message();
  EXPECT_EQ(plan->goal_seq(), 1u);
}

// A crowd observation older than crowd.max_age: a passive-safety stop whose
// message says how old the crowd is; a fresh one plans normally again.
TEST(robustness_sessions, StaleCrowdStopsTheRobotAndSaysSo) {
  const int domain = private_domain_id(0);
  auto server = start_server(domain, kRobot, {"--stats-period", "0"});
  Robot robot(domain, kRobot);
  ASSERT_TRUE(robot.matched()) << server->stderr_text();
  robot.goal(goal_of(kRobot, 1, 0.3));
  robot.crowd(two_people(kRobot, 1, 0.0));
  safewalk::RobotState s = state_at(kRobot, 0);
  std::optional<safewalk::WalkPlan> plan;
  for (int k = 0; k <= 23; ++k) {
    s = k == 0 ? state_at(kRobot, 0) : follow(s, *plan);
    plan = robot.plan_for(s);
    ASSERT_TRUE(plan) << "no plan for state " << s.seq();
    if (s.stamp() <= 0.5) {
      EXPECT_NE(plan->status(), safewalk::PLAN_EMERGENCY_STOP) << plan->message();
    }
    if (s.stamp() > 0.5 + 1e-6) {
      EXPECT_EQ(plan->status(), safewalk::PLAN_EMERGENCY_STOP) << "at " << s.stamp() << ": " << plan->message();
      EXPECT_FALSE(plan->samples().empty());
    }
  }
  EXPECT_NE(plan->message().find("crowd stale: observation 2.3 s old, crowd.max_age 0.5 s"), std::string::npos)
      << plan->message();
  robot.crowd(two_people(kRobot, 2, s.stamp() + plan->tau()));
  s = follow(s, *plan);
  plan = robot.plan_for(s);
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->message().find("crowd stale"), std::string::npos) << plan->message();
}

// A second DDS writer of the robot's states: its first state is answered
// with PLAN_INVALID_INPUT naming both writers, one line on stderr, every
// refused state counted (ServerDiagnostics.second_writer_samples); the
// first writer's states are planned, their plans noting the conflict, and
// not once mixed with the other's.
TEST(robustness_sessions, SecondWriterOfTheRobotsStatesIsRefusedAndReported) {
  constexpr int kIntruderStates = 10;
  const int domain = private_domain_id(0);
  auto server = start_server(domain, kRobot, {"--stats-period", "0.2", "--robot-timeout", "1"});
  Robot robot(domain, kRobot);
  ASSERT_TRUE(robot.matched()) << server->stderr_text();
  client::Reader<safewalk::ServerDiagnostics> diagnostics(robot.node);
  robot.goal(goal_of(kRobot, 1, 0.3));
  std::uint64_t seq = 0;
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(robot.plan_for(state_at(kRobot, ++seq)));

  Robot intruder(domain, kRobot);
  ASSERT_TRUE(intruder.states.wait_for_match(10s));
  const auto first_intruding = state_at(kRobot, 500);
  auto refusal = intruder.plan_for(first_intruding);
  ASSERT_TRUE(refusal) << "the second writer's state was not answered";
  EXPECT_EQ(refusal->status(), safewalk::PLAN_INVALID_INPUT);
  EXPECT_NE(refusal->message().find("two writers of robot 'robot' states: writer "), std::string::npos)
      << refusal->message();
  EXPECT_NE(refusal->message().find("planning from writer "), std::string::npos) << refusal->message();
  EXPECT_TRUE(refusal->samples().empty());
  for (int k = 1; k < kIntruderStates; ++k) intruder.states.write(state_at(kRobot, 500 + k));
  ASSERT_TRUE(intruder.states.wait_for_acknowledgments(5s));

  // The first writer is still planned for; its plans say there is a conflict.
  for (int k = 0; k < 3; ++k) {
    auto plan = robot.plan_for(state_at(kRobot, ++seq));
    ASSERT_TRUE(plan);
    EXPECT_EQ(plan->status(), safewalk::PLAN_WALKING) << plan->message();
    EXPECT_NE(plan->message().find("two writers of robot 'robot' states"), std::string::npos) << plan->message();
  }
  for (const auto& p : robot.others) EXPECT_EQ(p.state_seq(), 500u) << "a plan answered a state of neither writer";
  // Nothing was planned from the intruder's states but the one refusal.
  while (auto p = intruder.plans.wait_for_sample(300ms))
    EXPECT_TRUE(p->state_seq() <= seq) << "a plan answered the second writer's state " << p->state_seq();

  std::optional<safewalk::ServerDiagnostics> d;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    d = diagnostics.wait_for_sample(1s);
    if (d && d->states() == seq) break;
  }
  ASSERT_TRUE(d);
  EXPECT_EQ(d->second_writer_samples(), static_cast<std::uint64_t>(kIntruderStates));
  EXPECT_EQ(d->states(), seq);
  EXPECT_EQ(d->sessions(), 1u);
  const std::string err = server->stderr_text();
  EXPECT_EQ(count_lines_starting(err, "safewalk-server: two writers of robot 'robot' states"), 1) << err;
  EXPECT_NE(err.find("second writer " + std::to_string(kIntruderStates) + " samples"), std::string::npos) << err;

  // The conflict ends when the second writer has been silent for the timeout.
  std::this_thread::sleep_for(1500ms);
  auto later = robot.plan_for(state_at(kRobot, ++seq));
  ASSERT_TRUE(later);
  EXPECT_EQ(later->message().find("two writers"), std::string::npos) << later->message();
}
