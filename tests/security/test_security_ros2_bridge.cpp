// safewalk-ros2-bridge --security, end to end on a private domain: a secure
// safewalk-server and a secure robot participant (identity sim-a), the
// bridge as a process, and a plain "ROS 2 node" (tests/ros2/ros_participant.hpp)
// on the same domain. With the ros2-bridge-a identity a goal pose from ROS 2
// reaches the server (the robot's plans answer its goal_seq) and the plans
// come back to ROS 2 with the server's diagnostics; without credentials the
// bridge's safewalk side discovers nothing (its ROS 2 side still matches);
// with another robot's identity it cannot start.
#include "../dds/dds_test_support.hpp"
#include "../ros2/ros_participant.hpp"

#include "safewalk/client/node.hpp"

#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>

using namespace std::chrono_literals;
namespace client = safewalk::client;
namespace dm = diagnostic_msgs::msg;
using safewalk::test::ChildProcess;
using safewalk::test::RosPublisher;
using safewalk::test::RosSubscription;

namespace {

constexpr auto kHandshake = 20s;          // generous bound on a secure match (handshakes take ~1 s)
constexpr auto kRosMatch = 10000ms;       // bound on a plain match of the ROS 2 side
constexpr auto kGoalTimeout = 20s;        // bound on a goal pose's way to a plan once matched
constexpr auto kRefusalWindow = 6s;       // how long an uncredentialed bridge must stay unheard
constexpr auto kStatePeriod = 50ms;       // one state this often, as a robot at the server's period
constexpr auto kSampleWait = 100ms;       // one wait for a plan or a ROS 2 message
constexpr const char* kRobotA = "a";
constexpr const char* kRobotB = "b";
constexpr const char* kFrame = "world";
constexpr const char* kStatsPeriod = "0.5";  // s, the server's --stats-period (diagnostics for the bridge)
constexpr double kGoalX = 2.0;            // m, the goal pose sent from ROS 2
constexpr double kGoalY = 0.5;
constexpr std::uint64_t kBridgeGoalSeq = 1;  // the bridge numbers its goals from 1

std::string role(const std::string& name) { return std::string(SAFEWALK_SECURITY_DIR) + "/" + name; }

std::unique_ptr<ChildProcess> start_server(int domain) {
  return std::make_unique<ChildProcess>(
      SAFEWALK_SERVER_BIN, std::vector<std::string>{"--domain", std::to_string(domain), "--robot-id", kRobotA,
                                                    "--security", role("server"), "--stats-period", kStatsPeriod});
}

std::unique_ptr<ChildProcess> start_bridge(int domain, const std::string& robot_id, const std::string& security) {
  std::vector<std::string> args{"--domain", std::to_string(domain), "--robot-id", robot_id, "--frame-id", kFrame};
  if (!security.empty()) {
    args.push_back("--security");
    args.push_back(security);
  }
  return std::make_unique<ChildProcess>(SAFEWALK_ROS2_BRIDGE_BIN, args);
}

geometry_msgs::msg::PoseStamped goal_pose() {
  geometry_msgs::msg::PoseStamped p;
  p.header().frame_id(kFrame);
  p.pose().position().x(kGoalX);
  p.pose().position().y(kGoalY);
  p.pose().orientation().w(1.0);
  return p;
}

bool has_key(const dm::DiagnosticArray& a, const std::string& key) {
  for (const auto& s : a.status())
    for (const auto& kv : s.values())
      if (kv.key() == key) return true;
  return false;
}

int exit_code(ChildProcess& p, std::chrono::milliseconds timeout) {
  const auto status = p.wait_exit(timeout);
  if (!status) return -1;
  return WIFEXITED(*status) ? WEXITSTATUS(*status) : -2;
}

// The secure server, a secure robot (states in, plans out) and the ROS 2
// node; the bridge is started by each test.
class security_ros2_bridge : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = safewalk::test::private_domain_id();
    server_ = start_server(domain_);
    robot_ = std::make_unique<client::Node>(domain_, client::NodeOptions{"", role("sim-a"), kRobotA});
    states_ = std::make_unique<client::Writer<safewalk::RobotState>>(*robot_);
    plans_ = std::make_unique<client::Reader<safewalk::WalkPlan>>(*robot_);
    ASSERT_TRUE(states_->wait_for_match(kHandshake) && plans_->wait_for_match(kHandshake)) << server_->stderr_text();
    ros_ = std::make_unique<safewalk::test::RosParticipant>(domain_);
    goal_poses_ = std::make_unique<RosPublisher<geometry_msgs::msg::PoseStampedPubSubType>>(*ros_, "rt/goal_pose");
    paths_ = std::make_unique<RosSubscription<nav_msgs::msg::PathPubSubType>>(*ros_, "rt/safewalk/com_path");
    diagnostics_ = std::make_unique<RosSubscription<dm::DiagnosticArrayPubSubType>>(*ros_, "rt/diagnostics");
  }
  void TearDown() override {
    for (auto* process : {bridge_.get(), server_.get()}) {
      if (process == nullptr || !process->running()) continue;
      process->signal(SIGTERM);
      EXPECT_TRUE(process->wait_exit(5s).has_value()) << "a process ignored SIGTERM";
    }
  }
  // The ROS 2 side of the bridge is matched: plain DDS, whatever the credentials.
  void expect_ros_side_matched() {
    ASSERT_TRUE(goal_poses_->wait_for_match(kRosMatch)) << "bridge did not start: " << bridge_->stderr_text();
    ASSERT_TRUE(paths_->wait_for_match(kRosMatch));
    ASSERT_TRUE(diagnostics_->wait_for_match(kRosMatch));
  }
  // Writes states one period apart for `window`; the plans' goal_seq seen
  // last, and whether the ROS 2 side got a Path.
  struct Seen {
    std::uint64_t goal_seq = 0;
    std::uint64_t plans = 0;
    bool path = false;
  };
  template <class Stop>
  Seen walk(std::chrono::steady_clock::duration window, Stop stop) {
    Seen seen;
    const auto end = std::chrono::steady_clock::now() + window;
    for (std::uint64_t seq = 1; std::chrono::steady_clock::now() < end; ++seq) {
      states_->write(safewalk::test::standing_state(kRobotA, seq));
      std::this_thread::sleep_for(kStatePeriod);
      while (auto plan = plans_->take()) {
        ++seen.plans;
        seen.goal_seq = plan->goal_seq();
      }
      if (paths_->wait_for(1ms, [](const nav_msgs::msg::Path&) { return true; })) seen.path = true;
      if (stop(seen)) break;
    }
    return seen;
  }

  int domain_ = 0;
  std::unique_ptr<ChildProcess> server_, bridge_;
  std::unique_ptr<client::Node> robot_;
  std::unique_ptr<client::Writer<safewalk::RobotState>> states_;
  std::unique_ptr<client::Reader<safewalk::WalkPlan>> plans_;
  std::unique_ptr<safewalk::test::RosParticipant> ros_;
  std::unique_ptr<RosPublisher<geometry_msgs::msg::PoseStampedPubSubType>> goal_poses_;
  std::unique_ptr<RosSubscription<nav_msgs::msg::PathPubSubType>> paths_;
  std::unique_ptr<RosSubscription<dm::DiagnosticArrayPubSubType>> diagnostics_;
};

}  // namespace

// With the ros2-bridge-a identity: the goal pose of the ROS 2 node is the
// goal the secure server's plans answer, the plans come back as Paths, and
// the server's diagnostics (read through the secure side) join /diagnostics.
TEST_F(security_ros2_bridge, WithCredentialsTheBridgeReachesTheServer) {
  bridge_ = start_bridge(domain_, kRobotA, role("ros2-bridge-a"));
  expect_ros_side_matched();
  // Goal poses are volatile: send one per period until the plans answer it
  // (the bridge's secure side may still be in its handshake).
  bool answered = false;
  const auto deadline = std::chrono::steady_clock::now() + kGoalTimeout;
  Seen seen;
  while (!answered && std::chrono::steady_clock::now() < deadline) {
    auto pose = goal_pose();
    goal_poses_->write(pose);
    seen = walk(kSampleWait * 5, [](const Seen& s) { return s.goal_seq != 0; });
    answered = seen.goal_seq != 0;
  }
  ASSERT_TRUE(answered) << "bridge: " << bridge_->stderr_text() << "\nserver: " << server_->stderr_text();
  EXPECT_GE(seen.goal_seq, kBridgeGoalSeq);
  const Seen after = walk(kGoalTimeout, [](const Seen& s) { return s.path; });
  EXPECT_TRUE(after.path) << bridge_->stderr_text();
  // The server's diagnostics (every --stats-period) join the next plan's
  // /diagnostics: walk on until one does.
  bool reported = false;
  const auto report_deadline = std::chrono::steady_clock::now() + kGoalTimeout;
  while (!reported && std::chrono::steady_clock::now() < report_deadline) {
    walk(kSampleWait * 5, [](const Seen&) { return false; });
    reported = diagnostics_
                   ->wait_for(1ms, [](const dm::DiagnosticArray& a) { return has_key(a, "server_version"); })
                   .has_value();
  }
  EXPECT_TRUE(reported) << "the server's diagnostics never reached /diagnostics";
}

// Without credentials the bridge's safewalk side matches nothing of the
// secure deployment: goal poses reach no plan and no Path is published,
// while the ROS 2 side matches as usual.
TEST_F(security_ros2_bridge, WithoutCredentialsTheBridgeDiscoversNothing) {
  bridge_ = start_bridge(domain_, kRobotA, "");
  expect_ros_side_matched();
  Seen seen;
  const auto end = std::chrono::steady_clock::now() + kRefusalWindow;
  while (std::chrono::steady_clock::now() < end) {
    auto pose = goal_pose();
    goal_poses_->write(pose);
    const Seen s = walk(kSampleWait * 5, [](const Seen&) { return false; });
    seen.plans += s.plans;
    seen.path = seen.path || s.path;
    seen.goal_seq = std::max(seen.goal_seq, s.goal_seq);
  }
  EXPECT_GT(seen.plans, 0u) << "the secure robot must be planned for meanwhile";
  EXPECT_EQ(seen.goal_seq, 0u) << "a goal pose through an uncredentialed bridge reached the server";
  EXPECT_FALSE(seen.path) << "an uncredentialed bridge received plans";
}

// Robot a's bridge identity cannot serve robot b: its endpoints in partition
// safewalk.b are refused at creation, one line and exit status 1.
TEST_F(security_ros2_bridge, AnotherRobotsIdentityCannotStart) {
  bridge_ = start_bridge(domain_, kRobotB, role("ros2-bridge-a"));
  EXPECT_EQ(exit_code(*bridge_, 30000ms), 1) << bridge_->stderr_text();
}
