// safewalk::ros2_bridge — the ROS 2 messages of the bridge, made from the
// safewalk wire types (pure functions, no DDS entity).
//
//   auto path = safewalk::ros2_bridge::com_path(plan, "world");
//   auto goal = safewalk::ros2_bridge::goal_from_pose(pose, options, seq);
//
// The ROS 2 types are generated from idl/ros2/ (safewalk::ros2_msgs); the
// safewalk types from idl/safewalk.idl (safewalk::idl).
#pragma once

#include "builtin_interfaces/msg/Time.h"
#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "geometry_msgs/msg/PoseStamped.h"
#include "nav_msgs/msg/Path.h"
#include "safewalk.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

#include <cstdint>
#include <optional>
#include <string>

namespace safewalk::ros2_bridge {

/// What the messages need to know besides the samples.
struct MessageOptions {
  std::string robot_id = "robot";
  std::string frame_id = "world";  ///< frame of every published message; goals in another one are refused
  double max_speed = 0.0;          ///< WalkGoal.max_speed (<= 0: the server's default)
  double foot_length = 0.24;       ///< m, along the foot's x axis (the server's robot.foot_length)
  double foot_width = 0.14;        ///< m, across the foot (robot.foot_width)
  double person_radius = 0.50;     ///< m, drawn for a Person whose radius is not positive (robot.person_radius)
};

/// Seconds on the robot's clock as builtin_interfaces/Time: sec = floor(t),
/// nanosec = the rest in [0, 1e9) (t = -0.25 gives {-1, 750000000}); a
/// non-finite time gives {0, 0}, a time outside int32 seconds is clamped.
builtin_interfaces::msg::Time to_ros_time(double seconds);
/// The inverse of to_ros_time (sec + nanosec * 1e-9).
double from_ros_time(const builtin_interfaces::msg::Time& t);

/// A GOAL_POSITION at the pose's (x, y) for options.robot_id with options.max_speed;
/// nullopt with *why set when the pose is in another frame than options.frame_id
/// or its position is not finite (the pose's orientation is not used: a position
/// goal has no heading).
std::optional<safewalk::WalkGoal> goal_from_pose(const geometry_msgs::msg::PoseStamped& pose,
                                                 const MessageOptions& options, std::uint64_t seq, std::string* why);

/// The planned CoM samples (N + 1 poses at z = 0, stamped with the sample
/// times, oriented along the CoM velocity), header stamp = the plan's stamp.
nav_msgs::msg::Path com_path(const safewalk::WalkPlan& plan, const MessageOptions& options);

/// The child frame of com_transform: "<robot id>/com".
std::string com_frame(const MessageOptions& options);

/// One transform from options.frame_id to com_frame(): the ground projection
/// of the CoM of the state the plan answers (samples[0], z = 0), turned by the
/// support foot's yaw; stamped with the plan's stamp. No transform when the
/// plan has no sample (a refused state).
tf2_msgs::msg::TFMessage com_transform(const safewalk::WalkPlan& plan, const MessageOptions& options);

/// Marker namespaces and their colours are named in messages.cpp.
/// A DELETEALL marker first (old markers vanish), then the support foot
/// (footsteps[0]) as a filled CUBE, then every previewed step as a closed
/// LINE_STRIP outline: 1 + footsteps.size() markers.
visualization_msgs::msg::MarkerArray footstep_markers(const safewalk::WalkPlan& plan, const MessageOptions& options);

/// A DELETEALL marker first, then per person a CYLINDER (its body at the
/// observation), a LINE_STRIP of its positions predicted at constant velocity
/// at the plan's sample times (as the planner predicts, p + v (t_k - stamp))
/// and a TEXT_VIEW_FACING with its id: 1 + 3 * people markers. Without a
/// crowd, the DELETEALL marker alone.
visualization_msgs::msg::MarkerArray people_markers(const safewalk::CrowdObservation* crowd,
                                                    const safewalk::WalkPlan& plan, const MessageOptions& options);

/// What the bridge itself has done (the second DiagnosticStatus).
struct BridgeCounters {
  std::uint64_t goals_forwarded = 0;
  std::uint64_t goals_refused = 0;
  std::string last_refusal;  ///< why the latest refused goal pose was refused (empty: none)
};

/// DiagnosticStatus.level of a plan: OK when walking, stopping, at the goal
/// or without a goal; WARN when mitigating a collision, stopping in an
/// emergency, refusing an input or when the latest goal was refused; ERROR
/// when the solver failed.
std::uint8_t diagnostic_level(const safewalk::WalkPlan& plan);

/// Two statuses: "safewalk/<robot id>" from the plan (level from
/// diagnostic_level, message = the plan's message, key-values status,
/// solve_ms, iterations, collision_delay, goal_seq, goal_fate, goal_message,
/// strategy, and with the server's diagnostics: plans, inputs_skipped,
/// states/goals/crowds_refused, solve_ms_p50/p99, server_version), and
/// "safewalk/<robot id>/ros2_bridge" (goals forwarded and refused, WARN with
/// the refusal as message after a refused goal pose). `plan` may be null
/// (no plan yet: the first status is STALE).
diagnostic_msgs::msg::DiagnosticArray diagnostics(const safewalk::WalkPlan* plan,
                                                  const safewalk::ServerDiagnostics* server,
                                                  const BridgeCounters& bridge, const MessageOptions& options,
                                                  const builtin_interfaces::msg::Time& stamp);

}  // namespace safewalk::ros2_bridge
