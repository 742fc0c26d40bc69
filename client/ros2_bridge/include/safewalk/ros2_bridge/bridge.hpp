// safewalk::ros2_bridge::Bridge — the safewalk topics seen from ROS 2, on
// Fast DDS alone (no ROS 2 installation).
//
//   safewalk::ros2_bridge::Bridge bridge(/*domain=*/0, options);
//   while (running) bridge.spin_once(std::chrono::milliseconds(50));
//
// One participant (safewalk::client::Node) holds both sides (under DDS
// Security the ROS 2 side has a plain participant of its own):
// - ROS 2 -> safewalk: rt/goal_pose (geometry_msgs/PoseStamped, what RViz's
//   "2D Goal Pose" publishes) -> safewalk/goal (a GOAL_POSITION);
// - safewalk -> ROS 2: at every plan of the robot, rt/safewalk/com_path
//   (nav_msgs/Path), rt/safewalk/footsteps and rt/safewalk/people
//   (visualization_msgs/MarkerArray), rt/diagnostics
//   (diagnostic_msgs/DiagnosticArray; also at once after a refused goal pose),
//   rt/tf (tf2_msgs/TFMessage: the frame "<robot id>/com").
// The rt/ topics carry the types rmw_fastrtps registers
// ("geometry_msgs::msg::dds_::PoseStamped_", unkeyed, XCDR1) with the QoS of
// an rclcpp default publisher / subscriber (RosQos below). docs/ros2.md.
#pragma once

#include "safewalk/client/node.hpp"
#include "safewalk/ros2_bridge/messages.hpp"

#include <memory>

namespace safewalk::ros2_bridge {

/// ROS 2 topic names as rmw_fastrtps spells them on DDS ("rt/" + the ROS name).
inline constexpr const char* kGoalPoseTopic = "rt/goal_pose";
inline constexpr const char* kComPathTopic = "rt/safewalk/com_path";
inline constexpr const char* kFootstepsTopic = "rt/safewalk/footsteps";
inline constexpr const char* kPeopleTopic = "rt/safewalk/people";
inline constexpr const char* kDiagnosticsTopic = "rt/diagnostics";
inline constexpr const char* kTfTopic = "rt/tf";

/// The QoS of rclcpp's default publisher and subscriber (rmw_qos_profile_default):
/// reliable, volatile, keep last 10; tf2_ros's TransformBroadcaster keeps the
/// last 100 (DynamicBroadcasterQoS).
inline constexpr int kRosHistoryDepth = 10;
inline constexpr int kTfHistoryDepth = 100;

class Bridge {
 public:
  /// Creates every entity on `domain` (throws client::DdsError). `qos_file`
  /// is the safewalk QoS profile file (client::resolve_qos_file).
  /// `security_dir` ("" = none) is a DDS Security role folder of
  /// scripts/security-setup (ros2-bridge or ros2-bridge-ID): the safewalk
  /// side then authenticates with it in partition safewalk.<robot id>, and
  /// the ROS 2 side runs on a second, plain participant (docs/security.md).
  Bridge(int domain, const MessageOptions& options, const std::string& qos_file = "",
         const std::string& security_dir = "");
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  /// Waits up to `timeout` for a plan; then forwards the goal poses
  /// received, keeps the latest crowd and server diagnostics of the robot,
  /// and publishes the ROS 2 messages of every plan of the robot taken.
  void spin_once(client::Duration timeout);

  const BridgeCounters& counters() const;
  /// Plans of the robot republished so far.
  std::uint64_t plans() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace safewalk::ros2_bridge
