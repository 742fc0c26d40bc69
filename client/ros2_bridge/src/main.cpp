// safewalk-ros2-bridge — the planner seen from ROS 2 (RViz, any ROS 2 node
// on rmw_fastrtps or another DDS rmw), on Fast DDS alone. docs/ros2.md.
//
//   safewalk-ros2-bridge [--domain N] [--robot-id ID] [--frame-id world] [--qos FILE]
//                        [--max-speed V] [--foot-length L] [--foot-width W]
//                        [--security DIR/ros2-bridge] [--version]
//
// Exit status: 0 at SIGINT/SIGTERM, 1 when the DDS entities cannot be
// created, 2 on a usage error.
#include "safewalk/ros2_bridge/bridge.hpp"

#include "safewalk/cli.hpp"
#include "safewalk/planner/config.hpp"

#include <csignal>
#include <iostream>

namespace {

constexpr auto kSpinPeriod = std::chrono::milliseconds(20);  // longest wait for a plan before polling the rest

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"safewalk-ros2-bridge: goals from rt/goal_pose, plans as nav_msgs/Path, markers and diagnostics"};
  const safewalk::planner::RobotParams robot;  // the server's defaults (config/server.yaml)
  safewalk::ros2_bridge::MessageOptions options;
  options.foot_length = robot.foot_length;
  options.foot_width = robot.foot_width;
  options.person_radius = robot.person_radius;
  int domain = 0;
  std::string qos;
  std::string security;  // DDS Security role folder of the safewalk side; "" = none
  app.add_option("--domain", domain, "DDS domain id = ROS_DOMAIN_ID (0..232)")->capture_default_str();
  app.add_option("--robot-id", options.robot_id, "robot id of the safewalk topics")->capture_default_str();
  app.add_option("--frame-id", options.frame_id,
                 "frame of the published messages (RViz's fixed frame); goal poses in another frame are refused")
      ->capture_default_str();
  app.add_option("--qos", qos, "safewalk QoS profile XML (default: $SAFEWALK_QOS_FILE, else config/qos.xml)");
  app.add_option("--max-speed", options.max_speed, "max_speed of the goals sent, m/s (<= 0: the server's default)")
      ->capture_default_str();
  app.add_option("--foot-length", options.foot_length, "foot length drawn, m (robot.foot_length)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--foot-width", options.foot_width, "foot width drawn, m (robot.foot_width)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--security", security,
                 "DDS Security role folder of scripts/security-setup for the safewalk side (DIR/ros2-bridge or "
                 "DIR/ros2-bridge-ID); the ROS 2 side stays plain (docs/security.md)");
  safewalk::cli::add_version_flag(app, "safewalk-ros2-bridge");
  if (const auto done = safewalk::cli::parse(app, argc, argv)) return *done;

  const sigset_t stop_signals = safewalk::cli::block_stop_signals();
  try {
    safewalk::ros2_bridge::Bridge bridge(domain, options, qos, security);
    std::cerr << "safewalk-ros2-bridge: domain " << domain << ", robot '" << options.robot_id << "', frame '"
              << options.frame_id << "'" << (security.empty() ? "" : ", DDS Security on the safewalk side") << '\n';
    while (!safewalk::cli::stop_requested(stop_signals)) bridge.spin_once(kSpinPeriod);
  } catch (const std::exception& e) {
    std::cerr << "safewalk-ros2-bridge: " << e.what() << '\n';
    return safewalk::cli::kExitContent;
  }
  return 0;
}
