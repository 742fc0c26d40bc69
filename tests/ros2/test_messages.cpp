// The ROS 2 messages the bridge makes: times, goals from poses, the CoM
// path, the footstep and people markers, the diagnostics.
#include "safewalk/ros2_bridge/messages.hpp"

#include "dds_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

namespace rb = safewalk::ros2_bridge;
namespace vm = visualization_msgs::msg;
namespace dm = diagnostic_msgs::msg;

namespace {

constexpr double kTol = 1e-12;

rb::MessageOptions options() {
  rb::MessageOptions o;
  o.robot_id = "robot";
  o.frame_id = "world";
  o.max_speed = 0.4;
  o.foot_length = 0.24;
  o.foot_width = 0.14;
  o.person_radius = 0.5;
  return o;
}

double yaw_of(const geometry_msgs::msg::Quaternion& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

std::string value_of(const dm::DiagnosticStatus& s, const std::string& key) {
  for (const auto& kv : s.values())
    if (kv.key() == key) return kv.value();
  return "<missing " + key + ">";
}

TEST(ros2_messages, times_split_into_seconds_and_nanoseconds) {
  auto t = rb::to_ros_time(1.25);
  EXPECT_EQ(t.sec(), 1);
  EXPECT_EQ(t.nanosec(), 250000000u);
  t = rb::to_ros_time(-0.25);  // floor: -1 s + 0.75 s
  EXPECT_EQ(t.sec(), -1);
  EXPECT_EQ(t.nanosec(), 750000000u);
  t = rb::to_ros_time(-2.0);
  EXPECT_EQ(t.sec(), -2);
  EXPECT_EQ(t.nanosec(), 0u);
  t = rb::to_ros_time(2.9999999999);  // rounds up to the next second, never nanosec = 1e9
  EXPECT_EQ(t.sec(), 3);
  EXPECT_EQ(t.nanosec(), 0u);
  t = rb::to_ros_time(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(t.sec(), 0);
  EXPECT_EQ(t.nanosec(), 0u);
  t = rb::to_ros_time(1e12);
  EXPECT_EQ(t.sec(), std::numeric_limits<std::int32_t>::max());
  t = rb::to_ros_time(-1e12);
  EXPECT_EQ(t.sec(), std::numeric_limits<std::int32_t>::min());
  for (int k = -50; k <= 50; ++k) {
    const double s = 0.1 * k + 1e-4 * k;
    const auto r = rb::to_ros_time(s);
    EXPECT_LT(r.nanosec(), 1000000000u) << s;
    EXPECT_NEAR(rb::from_ros_time(r), s, 1e-9) << s;
  }
}

TEST(ros2_messages, a_goal_pose_in_the_frame_becomes_a_position_goal) {
  geometry_msgs::msg::PoseStamped pose;
  pose.header().frame_id("world");
  pose.pose().position().x(2.5);
  pose.pose().position().y(-1.0);
  pose.pose().orientation().w(1.0);
  std::string why;
  const auto goal = rb::goal_from_pose(pose, options(), 7, &why);
  ASSERT_TRUE(goal.has_value()) << why;
  EXPECT_EQ(goal->robot_id(), "robot");
  EXPECT_EQ(goal->seq(), 7u);
  EXPECT_EQ(goal->mode(), safewalk::GOAL_POSITION);
  EXPECT_EQ(goal->position().x(), 2.5);
  EXPECT_EQ(goal->position().y(), -1.0);
  EXPECT_EQ(goal->max_speed(), 0.4);
}

TEST(ros2_messages, a_goal_pose_in_another_frame_or_not_finite_is_refused) {
  geometry_msgs::msg::PoseStamped pose;
  pose.header().frame_id("map");
  std::string why;
  EXPECT_FALSE(rb::goal_from_pose(pose, options(), 1, &why).has_value());
  EXPECT_NE(why.find("'map'"), std::string::npos) << why;
  EXPECT_NE(why.find("'world'"), std::string::npos) << why;
  pose.header().frame_id("world");
  pose.pose().position().x(std::numeric_limits<double>::infinity());
  why.clear();
  EXPECT_FALSE(rb::goal_from_pose(pose, options(), 1, &why).has_value());
  EXPECT_NE(why.find("not finite"), std::string::npos) << why;
}

TEST(ros2_messages, the_com_path_has_every_sample_at_its_time) {
  const safewalk::WalkPlan plan = safewalk::test::sample_plan(3);
  const auto path = rb::com_path(plan, options());
  EXPECT_EQ(path.header().frame_id(), "world");
  EXPECT_NEAR(rb::from_ros_time(path.header().stamp()), plan.stamp(), 1e-9);
  ASSERT_EQ(path.poses().size(), plan.samples().size());
  for (std::size_t k = 0; k < plan.samples().size(); ++k) {
    const auto& s = plan.samples()[k];
    const auto& p = path.poses()[k];
    EXPECT_EQ(p.header().frame_id(), "world");
    EXPECT_NEAR(rb::from_ros_time(p.header().stamp()), s.time(), 1e-9) << k;
    EXPECT_EQ(p.pose().position().x(), s.com().x());
    EXPECT_EQ(p.pose().position().y(), s.com().y());
    EXPECT_EQ(p.pose().position().z(), 0.0);
    EXPECT_NEAR(yaw_of(p.pose().orientation()), std::atan2(s.com_velocity().y(), s.com_velocity().x()), 1e-9);
  }
}

TEST(ros2_messages, the_com_frame_is_at_the_answered_state) {
  safewalk::WalkPlan plan = safewalk::test::sample_plan(3);
  plan.samples()[0].com().x(0.75);
  plan.samples()[0].com().y(-0.5);
  const auto tf = rb::com_transform(plan, options());
  ASSERT_EQ(tf.transforms().size(), 1u);
  const auto& t = tf.transforms()[0];
  EXPECT_EQ(t.header().frame_id(), "world");
  EXPECT_EQ(t.child_frame_id(), "robot/com");
  EXPECT_NEAR(rb::from_ros_time(t.header().stamp()), plan.stamp(), 1e-9);
  EXPECT_EQ(t.transform().translation().x(), 0.75);
  EXPECT_EQ(t.transform().translation().y(), -0.5);
  EXPECT_EQ(t.transform().translation().z(), 0.0);
  EXPECT_NEAR(yaw_of(t.transform().rotation()), plan.footsteps()[0].theta(), kTol);
  plan.samples().clear();  // a refused state's plan
  EXPECT_TRUE(rb::com_transform(plan, options()).transforms().empty());
}

TEST(ros2_messages, footsteps_are_a_delete_all_a_filled_support_foot_and_outlines) {
  const safewalk::WalkPlan plan = safewalk::test::sample_plan(3);
  const auto o = options();
  const auto array = rb::footstep_markers(plan, o);
  ASSERT_EQ(array.markers().size(), 1 + plan.footsteps().size());
  EXPECT_EQ(array.markers()[0].action(), vm::Marker_Constants::DELETEALL);
  const vm::Marker& support = array.markers()[1];
  EXPECT_EQ(support.type(), vm::Marker_Constants::CUBE);
  EXPECT_EQ(support.action(), vm::Marker_Constants::ADD);
  EXPECT_EQ(support.header().frame_id(), "world");
  EXPECT_EQ(support.scale().x(), o.foot_length);
  EXPECT_EQ(support.scale().y(), o.foot_width);
  EXPECT_EQ(support.pose().position().x(), plan.footsteps()[0].position().x());
  std::set<std::pair<std::string, std::int32_t>> ids;
  for (std::size_t i = 1; i < array.markers().size(); ++i) {
    const vm::Marker& m = array.markers()[i];
    const safewalk::Footstep& f = plan.footsteps()[i - 1];
    EXPECT_TRUE(ids.insert({m.ns(), m.id()}).second) << "repeated marker id";
    EXPECT_NEAR(yaw_of(m.pose().orientation()), f.theta(), kTol);
    EXPECT_EQ(m.pose().position().y(), f.position().y());
    if (i == 1) continue;
    EXPECT_EQ(m.type(), vm::Marker_Constants::LINE_STRIP);
    ASSERT_EQ(m.points().size(), 5u);
    EXPECT_EQ(m.points().front(), m.points().back());  // closed
    for (const auto& p : m.points()) {
      EXPECT_NEAR(std::abs(p.x()), 0.5 * o.foot_length, kTol);
      EXPECT_NEAR(std::abs(p.y()), 0.5 * o.foot_width, kTol);
    }
  }
}

TEST(ros2_messages, people_are_cylinders_with_predicted_tracks_and_ids) {
  const safewalk::WalkPlan plan = safewalk::test::sample_plan(3);
  safewalk::CrowdObservation crowd = safewalk::test::crowd_of("robot", 1, 2, 0.4);
  crowd.stamp(1.0);
  crowd.people()[1].radius(0.0);  // the configured person radius stands for it
  crowd.people()[1].velocity().y(-0.25);
  const auto o = options();
  const auto array = rb::people_markers(&crowd, plan, o);
  ASSERT_EQ(array.markers().size(), 1 + 3 * crowd.people().size());
  EXPECT_EQ(array.markers()[0].action(), vm::Marker_Constants::DELETEALL);
  for (std::size_t i = 0; i < crowd.people().size(); ++i) {
    const safewalk::Person& p = crowd.people()[i];
    const vm::Marker& body = array.markers()[1 + 3 * i];
    const vm::Marker& track = array.markers()[2 + 3 * i];
    const vm::Marker& label = array.markers()[3 + 3 * i];
    const double r = i == 0 ? 0.4 : o.person_radius;
    EXPECT_EQ(body.type(), vm::Marker_Constants::CYLINDER);
    EXPECT_EQ(body.scale().x(), 2 * r);
    EXPECT_EQ(body.pose().position().x(), p.position().x());
    EXPECT_EQ(track.type(), vm::Marker_Constants::LINE_STRIP);
    ASSERT_EQ(track.points().size(), plan.samples().size());
    for (std::size_t k = 0; k < plan.samples().size(); ++k) {
      const double dt = plan.samples()[k].time() - crowd.stamp();
      EXPECT_NEAR(track.points()[k].x(), p.position().x() + dt * p.velocity().x(), kTol);
      EXPECT_NEAR(track.points()[k].y(), p.position().y() + dt * p.velocity().y(), kTol);
    }
    EXPECT_EQ(label.type(), vm::Marker_Constants::TEXT_VIEW_FACING);
    EXPECT_EQ(label.text(), std::to_string(p.id()));
  }
  EXPECT_EQ(rb::people_markers(nullptr, plan, o).markers().size(), 1u);
}

TEST(ros2_messages, diagnostic_levels_follow_the_plan_status) {
  safewalk::WalkPlan plan = safewalk::test::sample_plan(3);
  plan.goal_fate(safewalk::GOAL_ACCEPTED);
  const std::pair<safewalk::PlanStatus, std::uint8_t> cases[] = {
      {safewalk::PLAN_WALKING, dm::DiagnosticStatus_Constants::OK},
      {safewalk::PLAN_STOPPING, dm::DiagnosticStatus_Constants::OK},
      {safewalk::PLAN_GOAL_REACHED, dm::DiagnosticStatus_Constants::OK},
      {safewalk::PLAN_NO_GOAL, dm::DiagnosticStatus_Constants::OK},
      {safewalk::PLAN_COLLISION_MITIGATION, dm::DiagnosticStatus_Constants::WARN},
      {safewalk::PLAN_EMERGENCY_STOP, dm::DiagnosticStatus_Constants::WARN},
      {safewalk::PLAN_INVALID_INPUT, dm::DiagnosticStatus_Constants::WARN},
      {safewalk::PLAN_SOLVER_FAILURE, dm::DiagnosticStatus_Constants::ERROR},
  };
  for (const auto& [status, level] : cases) {
    plan.status(status);
    EXPECT_EQ(rb::diagnostic_level(plan), level) << status;
  }
  plan.status(safewalk::PLAN_WALKING);
  plan.goal_fate(safewalk::GOAL_REFUSED);
  EXPECT_EQ(rb::diagnostic_level(plan), dm::DiagnosticStatus_Constants::WARN);
}

TEST(ros2_messages, diagnostics_carry_the_plan_the_server_and_the_bridge) {
  const safewalk::WalkPlan plan = safewalk::test::sample_plan(3);  // mitigating, goal refused
  safewalk::ServerDiagnostics server;
  server.robot_id("robot");
  server.version("9.8.7");
  server.inputs_skipped(4);
  server.goals_refused(2);
  server.solve_ms_p50(0.5);
  server.solve_ms_p99(1.5);
  rb::BridgeCounters bridge;
  bridge.goals_forwarded = 3;
  const auto stamp = rb::to_ros_time(plan.stamp());

  auto array = rb::diagnostics(&plan, nullptr, bridge, options(), stamp);
  ASSERT_EQ(array.status().size(), 2u);
  const dm::DiagnosticStatus& s = array.status()[0];
  EXPECT_EQ(s.name(), "safewalk/robot");
  EXPECT_EQ(s.level(), dm::DiagnosticStatus_Constants::WARN);
  EXPECT_EQ(s.message(), plan.message());
  EXPECT_EQ(value_of(s, "status"), "PLAN_COLLISION_MITIGATION");
  EXPECT_EQ(value_of(s, "solve_ms"), "0.42");
  EXPECT_EQ(value_of(s, "iterations"), "12");
  EXPECT_EQ(value_of(s, "collision_delay"), "7");
  EXPECT_EQ(value_of(s, "goal_fate"), "GOAL_REFUSED");
  EXPECT_EQ(value_of(s, "goal_message"), plan.goal_message());
  EXPECT_EQ(value_of(s, "tau"), "0.1");
  EXPECT_EQ(value_of(s, "sqp_method"), "safe");
  EXPECT_EQ(value_of(s, "sqp_newton_iterations"), "4");
  EXPECT_EQ(value_of(s, "sqp_first_feasible_iteration"), "2");
  EXPECT_EQ(value_of(s, "sqp_relaxed"), "true");
  EXPECT_EQ(value_of(s, "sqp_factorizations"), "17");
  EXPECT_EQ(value_of(s, "sqp_factorization_lower_bound"), "6");
  EXPECT_EQ(value_of(s, "sqp_termination"), "feasible");
  EXPECT_EQ(value_of(s, "inputs_skipped"), "<missing inputs_skipped>");  // no server diagnostics heard
  EXPECT_EQ(array.status()[1].name(), "safewalk/robot/ros2_bridge");
  EXPECT_EQ(array.status()[1].level(), dm::DiagnosticStatus_Constants::OK);
  EXPECT_EQ(value_of(array.status()[1], "goals_forwarded"), "3");

  bridge.goals_refused = 1;
  bridge.last_refusal = "goal pose in frame 'map'";
  array = rb::diagnostics(&plan, &server, bridge, options(), stamp);
  const dm::DiagnosticStatus& t = array.status()[0];
  EXPECT_EQ(value_of(t, "server_version"), "9.8.7");
  EXPECT_EQ(value_of(t, "inputs_skipped"), "4");
  EXPECT_EQ(value_of(t, "goals_refused"), "2");
  EXPECT_EQ(value_of(t, "solve_ms_p50"), "0.5");
  EXPECT_EQ(value_of(t, "solve_ms_p99"), "1.5");
  EXPECT_EQ(array.status()[1].level(), dm::DiagnosticStatus_Constants::WARN);
  EXPECT_EQ(array.status()[1].message(), bridge.last_refusal);
  EXPECT_EQ(value_of(array.status()[1], "goals_refused"), "1");

  array = rb::diagnostics(nullptr, nullptr, bridge, options(), stamp);
  EXPECT_EQ(array.status()[0].level(), dm::DiagnosticStatus_Constants::STALE);
}

}  // namespace
