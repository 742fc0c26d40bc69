// safewalk-ros2-bridge as a process on a private domain, seen from a
// "ROS 2 node" built from the ROS 2 message definitions alone
// (ros_participant.hpp: the types of idl/ros2/, the rt/ topics, the QoS of
// rclcpp's defaults), with the safewalk side checked through the client
// library: goal poses become WalkGoals; with the real safewalk-server and a
// state writer, every plan comes back as a Path, two MarkerArrays, a
// DiagnosticArray and a transform that match it, and the server's own
// diagnostics join the DiagnosticArray.
#include "dds_test_support.hpp"
#include "ros_participant.hpp"

#include "safewalk/client/convert.hpp"
#include "safewalk/client/node.hpp"
#include "safewalk/version.hpp"

#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <thread>

using namespace std::chrono_literals;
namespace client = safewalk::client;
namespace dm = diagnostic_msgs::msg;
namespace vm = visualization_msgs::msg;
using safewalk::test::ChildProcess;
using safewalk::test::RosPublisher;
using safewalk::test::RosSubscription;

namespace {

constexpr const char* kRobot = "robot";
constexpr const char* kFrame = "world";
constexpr double kMaxSpeed = 0.4;
constexpr std::size_t kPeople = 2;
// The bridge meets the server on its own time: states are sent, one period
// apart, until a plan shows the goal (at most this long).
constexpr auto kGoalTimeout = std::chrono::seconds(10);
constexpr auto kStatePeriod = std::chrono::milliseconds(50);
constexpr const char* kStatsPeriod = "0.5";  // s, the server's --stats-period

std::string value_of(const dm::DiagnosticStatus& s, const std::string& key) {
  for (const auto& kv : s.values())
    if (kv.key() == key) return kv.value();
  return "<missing " + key + ">";
}

geometry_msgs::msg::PoseStamped goal_pose(const char* frame, double x, double y) {
  geometry_msgs::msg::PoseStamped p;
  p.header().frame_id(frame);
  p.pose().position().x(x);
  p.pose().position().y(y);
  p.pose().orientation().w(1.0);
  return p;
}

bool same_time(const builtin_interfaces::msg::Time& a, const builtin_interfaces::msg::Time& b) {
  return a.sec() == b.sec() && a.nanosec() == b.nanosec();
}

// The stamp the bridge gives the messages of `plan`: its stamp, whole
// seconds and nanoseconds.
builtin_interfaces::msg::Time stamp_of(const safewalk::WalkPlan& plan) {
  const double floor = std::floor(plan.stamp());
  builtin_interfaces::msg::Time t;
  t.sec(static_cast<std::int32_t>(floor));
  t.nanosec(static_cast<std::uint32_t>(std::llround((plan.stamp() - floor) * 1e9)));
  return t;
}

class ros2_bridge : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = safewalk::test::private_domain_id();
    bridge_ = std::make_unique<ChildProcess>(
        SAFEWALK_ROS2_BRIDGE_BIN,
        std::vector<std::string>{"--domain", std::to_string(domain_), "--robot-id", kRobot, "--frame-id", kFrame,
                                 "--max-speed", std::to_string(kMaxSpeed)});
    ros_ = std::make_unique<safewalk::test::RosParticipant>(domain_);
    goal_poses_ = std::make_unique<RosPublisher<geometry_msgs::msg::PoseStampedPubSubType>>(*ros_, "rt/goal_pose");
    paths_ = std::make_unique<RosSubscription<nav_msgs::msg::PathPubSubType>>(*ros_, "rt/safewalk/com_path");
    footsteps_ = std::make_unique<RosSubscription<vm::MarkerArrayPubSubType>>(*ros_, "rt/safewalk/footsteps");
    people_ = std::make_unique<RosSubscription<vm::MarkerArrayPubSubType>>(*ros_, "rt/safewalk/people");
    diagnostics_ = std::make_unique<RosSubscription<dm::DiagnosticArrayPubSubType>>(*ros_, "rt/diagnostics");
    tf_ = std::make_unique<RosSubscription<tf2_msgs::msg::TFMessagePubSubType>>(*ros_, "rt/tf");
    node_ = std::make_unique<client::Node>(domain_);
    ASSERT_TRUE(goal_poses_->wait_for_match(10s)) << "bridge did not start: " << bridge_->stderr_text();
    ASSERT_TRUE(paths_->wait_for_match(10s));
    ASSERT_TRUE(footsteps_->wait_for_match(10s));
    ASSERT_TRUE(people_->wait_for_match(10s));
    ASSERT_TRUE(diagnostics_->wait_for_match(10s));
    ASSERT_TRUE(tf_->wait_for_match(10s));
  }
  void TearDown() override {
    for (auto* process : {bridge_.get(), server_.get()}) {
      if (process == nullptr || !process->running()) continue;
      process->signal(SIGTERM);
      const auto status = process->wait_exit(5s);
      ASSERT_TRUE(status.has_value()) << "a process ignored SIGTERM";
      EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << "status " << *status;
    }
  }

  // A goal pose in the frame becomes a WalkGoal, seen on the safewalk side.
  void expect_goal_pose_forwarded(client::Reader<safewalk::WalkGoal>& goals) {
    ASSERT_TRUE(goals.wait_for_match(10s));
    auto pose = goal_pose(kFrame, 2.0, 0.5);
    ASSERT_TRUE(goal_poses_->write(pose));
    const auto goal = goals.wait_for_sample(5s);
    ASSERT_TRUE(goal.has_value()) << bridge_->stderr_text();
    EXPECT_EQ(goal->robot_id(), kRobot);
    EXPECT_EQ(goal->mode(), safewalk::GOAL_POSITION);
    EXPECT_EQ(goal->position().x(), 2.0);
    EXPECT_EQ(goal->position().y(), 0.5);
    EXPECT_EQ(goal->max_speed(), kMaxSpeed);
    EXPECT_EQ(goal->seq(), 1u);
  }

  int domain_ = 0;
  std::unique_ptr<ChildProcess> bridge_, server_;
  std::unique_ptr<safewalk::test::RosParticipant> ros_;
  std::unique_ptr<RosPublisher<geometry_msgs::msg::PoseStampedPubSubType>> goal_poses_;
  std::unique_ptr<RosSubscription<nav_msgs::msg::PathPubSubType>> paths_;
  std::unique_ptr<RosSubscription<vm::MarkerArrayPubSubType>> footsteps_, people_;
  std::unique_ptr<RosSubscription<dm::DiagnosticArrayPubSubType>> diagnostics_;
  std::unique_ptr<RosSubscription<tf2_msgs::msg::TFMessagePubSubType>> tf_;
  std::unique_ptr<client::Node> node_;
};

TEST_F(ros2_bridge, a_goal_pose_becomes_a_walk_goal_and_another_frame_is_refused) {
  client::Reader<safewalk::WalkGoal> goals(*node_);
  expect_goal_pose_forwarded(goals);
  if (HasFatalFailure()) return;

  auto elsewhere = goal_pose("map", 5.0, 5.0);
  ASSERT_TRUE(goal_poses_->write(elsewhere));
  // The refusal is reported at once on rt/diagnostics (no plan yet: STALE planner status).
  const auto report = diagnostics_->wait_for(5s, [](const dm::DiagnosticArray& a) {
    return a.status().size() == 2 && a.status()[1].level() == dm::DiagnosticStatus_Constants::WARN;
  });
  ASSERT_TRUE(report.has_value());
  EXPECT_EQ(report->status()[0].name(), "safewalk/robot");
  EXPECT_EQ(report->status()[0].level(), dm::DiagnosticStatus_Constants::STALE);
  EXPECT_EQ(report->status()[1].name(), "safewalk/robot/ros2_bridge");
  EXPECT_NE(report->status()[1].message().find("'map'"), std::string::npos) << report->status()[1].message();
  EXPECT_EQ(value_of(report->status()[1], "goals_forwarded"), "1");
  EXPECT_EQ(value_of(report->status()[1], "goals_refused"), "1");
  EXPECT_FALSE(goals.take().has_value()) << "a goal in another frame was forwarded";
  EXPECT_NE(bridge_->stderr_text().find("frame 'map', not in 'world'"), std::string::npos) << bridge_->stderr_text();
}

TEST_F(ros2_bridge, plans_of_the_real_server_come_back_as_path_markers_and_diagnostics) {
  server_ = std::make_unique<ChildProcess>(
      SAFEWALK_SERVER_BIN, std::vector<std::string>{"--domain", std::to_string(domain_), "--robot-id", kRobot,
                                                    "--stats-period", kStatsPeriod});
  client::Writer<safewalk::RobotState> states(*node_);
  client::Writer<safewalk::CrowdObservation> crowds(*node_);
  client::Reader<safewalk::WalkPlan> plans(*node_);
  ASSERT_TRUE(states.wait_for_match(10s)) << "server did not start: " << server_->stderr_text();
  ASSERT_TRUE(crowds.wait_for_match(10s, 2));  // the server and the bridge
  ASSERT_TRUE(plans.wait_for_match(10s));

  auto pose = goal_pose(kFrame, 3.0, 0.5);
  ASSERT_TRUE(goal_poses_->write(pose));
  crowds.write(safewalk::test::crowd_of(kRobot, 1, kPeople));
  ASSERT_TRUE(crowds.wait_for_acknowledgments(5s));

  // Lockstep until a plan reports the bridge's goal as accepted.
  std::optional<safewalk::WalkPlan> plan;
  std::uint64_t seq = 0;
  const auto deadline = std::chrono::steady_clock::now() + kGoalTimeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (seq > 0) std::this_thread::sleep_for(kStatePeriod);
    states.write(safewalk::test::standing_state(kRobot, ++seq));
    plan = plans.wait_for_sample(5s);
    ASSERT_TRUE(plan.has_value()) << "no plan for state " << seq << ": " << server_->stderr_text();
    ASSERT_EQ(plan->state_seq(), seq);
    if (plan->goal_fate() == safewalk::GOAL_ACCEPTED && plan->goal_seq() == 1) break;
  }
  ASSERT_EQ(plan->goal_fate(), safewalk::GOAL_ACCEPTED) << "the goal pose never reached the server";
  const auto stamp = stamp_of(*plan);

  const auto path =
      paths_->wait_for(5s, [&](const nav_msgs::msg::Path& p) { return same_time(p.header().stamp(), stamp); });
  ASSERT_TRUE(path.has_value()) << "no Path for the plan of state " << seq;
  EXPECT_EQ(path->header().frame_id(), kFrame);
  ASSERT_EQ(path->poses().size(), plan->samples().size());
  ASSERT_GE(plan->samples().size(), 2u);  // N + 1 samples
  for (std::size_t k = 0; k < plan->samples().size(); ++k) {
    const auto& s = plan->samples()[k];
    const auto& p = path->poses()[k];
    EXPECT_EQ(p.pose().position().x(), s.com().x()) << k;
    EXPECT_EQ(p.pose().position().y(), s.com().y()) << k;
    EXPECT_NEAR(p.header().stamp().sec() + 1e-9 * p.header().stamp().nanosec(), s.time(), 1e-9) << k;
  }

  const auto steps = footsteps_->wait_for(5s, [&](const vm::MarkerArray& a) {
    return !a.markers().empty() && same_time(a.markers()[0].header().stamp(), stamp);
  });
  ASSERT_TRUE(steps.has_value());
  ASSERT_EQ(steps->markers().size(), 1 + plan->footsteps().size());
  EXPECT_EQ(steps->markers()[0].action(), vm::Marker_Constants::DELETEALL);
  EXPECT_EQ(steps->markers()[1].type(), vm::Marker_Constants::CUBE);
  EXPECT_EQ(steps->markers()[1].pose().position().x(), plan->footsteps()[0].position().x());

  const auto bodies = people_->wait_for(5s, [&](const vm::MarkerArray& a) {
    return !a.markers().empty() && same_time(a.markers()[0].header().stamp(), stamp);
  });
  ASSERT_TRUE(bodies.has_value());
  ASSERT_EQ(bodies->markers().size(), 1 + 3 * kPeople);
  EXPECT_EQ(bodies->markers()[1].type(), vm::Marker_Constants::CYLINDER);
  EXPECT_EQ(bodies->markers()[2].points().size(), plan->samples().size());

  const auto tf = tf_->wait_for(5s, [&](const tf2_msgs::msg::TFMessage& m) {
    return m.transforms().size() == 1 && same_time(m.transforms()[0].header().stamp(), stamp);
  });
  ASSERT_TRUE(tf.has_value());
  EXPECT_EQ(tf->transforms()[0].header().frame_id(), kFrame);
  EXPECT_EQ(tf->transforms()[0].child_frame_id(), "robot/com");
  EXPECT_EQ(tf->transforms()[0].transform().translation().x(), plan->samples()[0].com().x());
  EXPECT_EQ(tf->transforms()[0].transform().translation().y(), plan->samples()[0].com().y());

  const auto report = diagnostics_->wait_for(
      5s, [&](const dm::DiagnosticArray& a) { return same_time(a.header().stamp(), stamp) && !a.status().empty(); });
  ASSERT_TRUE(report.has_value());
  const dm::DiagnosticStatus& status = report->status()[0];
  EXPECT_EQ(status.name(), "safewalk/robot");
  EXPECT_EQ(status.message(), plan->message());
  EXPECT_EQ(value_of(status, "status"), client::to_string(plan->status()));
  EXPECT_EQ(value_of(status, "goal_fate"), "GOAL_ACCEPTED");
  EXPECT_EQ(value_of(status, "collision_delay"), std::to_string(plan->collision_delay()));
  EXPECT_EQ(value_of(status, "iterations"), std::to_string(plan->stats().iterations()));
  const std::uint8_t expected_level =
      plan->status() == safewalk::PLAN_SOLVER_FAILURE ? dm::DiagnosticStatus_Constants::ERROR
      : plan->status() == safewalk::PLAN_WALKING || plan->status() == safewalk::PLAN_STOPPING
          ? dm::DiagnosticStatus_Constants::OK
          : dm::DiagnosticStatus_Constants::WARN;
  EXPECT_EQ(status.level(), expected_level) << client::to_string(plan->status());

  // The server's own diagnostics (safewalk/diagnostics, every
  // kStatsPeriod s) join the planner's status once heard.
  std::optional<dm::DiagnosticArray> with_server;
  const auto stats_deadline = std::chrono::steady_clock::now() + kGoalTimeout;
  while (!with_server && std::chrono::steady_clock::now() < stats_deadline) {
    std::this_thread::sleep_for(kStatePeriod);
    states.write(safewalk::test::standing_state(kRobot, ++seq));
    plan = plans.wait_for_sample(5s);
    ASSERT_TRUE(plan.has_value()) << "no plan for state " << seq;
    const auto next = stamp_of(*plan);
    const auto array = diagnostics_->wait_for(5s, [&](const dm::DiagnosticArray& a) {
      return same_time(a.header().stamp(), next) && !a.status().empty();
    });
    ASSERT_TRUE(array.has_value()) << "no DiagnosticArray for the plan of state " << seq;
    if (value_of(array->status()[0], "server_version") == safewalk::kVersion) with_server = array;
  }
  ASSERT_TRUE(with_server.has_value()) << "the server's diagnostics never reached /diagnostics";
  const dm::DiagnosticStatus& s = with_server->status()[0];
  EXPECT_GE(std::stoull(value_of(s, "plans")), 1u);
  EXPECT_EQ(value_of(s, "states_refused"), "0");
  EXPECT_EQ(value_of(s, "goals_refused"), "0");
  EXPECT_GT(std::stod(value_of(s, "solve_ms_p50")), 0.0);
  EXPECT_GE(std::stod(value_of(s, "solve_ms_p99")), std::stod(value_of(s, "solve_ms_p50")));
  EXPECT_NE(value_of(s, "inputs_skipped"), "<missing inputs_skipped>");
}

// The same participants through a Fast DDS discovery server
// (fast-discovery-server, Debian package fastdds-tools): with
// ROS_DISCOVERY_SERVER set, every participant of this process and of the
// processes it starts is a client of that server, and a process started
// without the variable (simple discovery) meets none of them.
class ros2_bridge_discovery_server : public ros2_bridge {
 protected:
  void SetUp() override {
    // A port of this test's own: the private domain is unique on the machine.
    const int port = kDiscoveryPortBase + safewalk::test::private_domain_id();
    discovery_server_ = std::make_unique<ChildProcess>(
        FAST_DISCOVERY_SERVER_BIN, std::vector<std::string>{"-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)});
    const std::string locator = "127.0.0.1:" + std::to_string(port);
    ASSERT_EQ(setenv("ROS_DISCOVERY_SERVER", locator.c_str(), 1), 0);
    ros2_bridge::SetUp();
  }
  void TearDown() override {
    ros2_bridge::TearDown();
    unsetenv("ROS_DISCOVERY_SERVER");
    discovery_server_.reset();
  }
  static constexpr int kDiscoveryPortBase = 21000;  // + the private domain id
  std::unique_ptr<ChildProcess> discovery_server_;
};

TEST_F(ros2_bridge_discovery_server, goal_poses_reach_safewalk_through_the_server_only) {
  ASSERT_TRUE(discovery_server_->running()) << discovery_server_->stderr_text();
  client::Reader<safewalk::WalkGoal> goals(*node_);
  expect_goal_pose_forwarded(goals);
  if (HasFatalFailure()) return;

  // The server and the simulator, clients of the discovery server, walk in
  // lockstep; a simulator with simple discovery alone finds no planner.
  server_ = std::make_unique<ChildProcess>(
      SAFEWALK_SERVER_BIN, std::vector<std::string>{"--domain", std::to_string(domain_), "--robot-id", kRobot});
  const std::vector<std::string> sim_args{"--scenario",
                                          SAFEWALK_SOURCE_DIR "/config/scenarios/demo.yaml",
                                          "--domain",
                                          std::to_string(domain_),
                                          "--robot-id",
                                          kRobot,
                                          "--duration",
                                          "1",
                                          "--discovery-timeout",
                                          "10"};
  {
    ChildProcess sim(SAFEWALK_SIM_BIN, sim_args);
    const auto status = sim.wait_exit(60s);
    ASSERT_TRUE(status.has_value()) << "safewalk-sim did not finish";
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << sim.stderr_text();
  }
  const std::string locator = std::getenv("ROS_DISCOVERY_SERVER");
  unsetenv("ROS_DISCOVERY_SERVER");
  std::vector<std::string> outsider_args = sim_args;
  outsider_args.back() = "2";  // --discovery-timeout
  ChildProcess outsider(SAFEWALK_SIM_BIN, outsider_args);
  ASSERT_EQ(setenv("ROS_DISCOVERY_SERVER", locator.c_str(), 1), 0);
  const auto status = outsider.wait_exit(60s);
  ASSERT_TRUE(status.has_value()) << "safewalk-sim did not finish";
  EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 1) << "a simulator without ROS_DISCOVERY_SERVER ran";
  EXPECT_NE(outsider.stderr_text().find("no planner found"), std::string::npos) << outsider.stderr_text();
}

}  // namespace
