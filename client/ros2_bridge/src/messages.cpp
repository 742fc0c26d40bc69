// safewalk::ros2_bridge — ROS 2 messages from the safewalk wire types.
#include "safewalk/ros2_bridge/messages.hpp"

#include "safewalk/client/convert.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace safewalk::ros2_bridge {

namespace vm = visualization_msgs::msg;
namespace dm = diagnostic_msgs::msg;

namespace {

constexpr double kNanosPerSecond = 1e9;
constexpr std::int64_t kNanosPerSecondInt = 1000000000;

// Marker namespaces (RViz lists them under the MarkerArray display).
constexpr const char* kSupportNs = "support_foot";
constexpr const char* kStepsNs = "previewed_steps";
constexpr const char* kPeopleNs = "people";
constexpr const char* kPredictionsNs = "predictions";
constexpr const char* kPeopleIdsNs = "people_ids";

constexpr double kFootThickness = 0.02;        // m, height of the support-foot cube
constexpr double kStepLineWidth = 0.01;        // m, width of a previewed step's outline
constexpr double kPersonHeight = 1.70;         // m, height of a person's cylinder
constexpr double kPredictionLineWidth = 0.03;  // m, width of a person's predicted track
constexpr double kIdTextHeight = 0.25;         // m, height of a person's id text
constexpr double kIdTextLift = 0.20;           // m, the id text above the cylinder
constexpr double kHeadingMinSpeed = 1e-3;      // m/s; slower CoM samples keep the previous heading

struct Rgba {
  float r, g, b, a;
};
constexpr Rgba kSupportColour{0.1f, 0.7f, 0.2f, 0.9f};    // green, filled
constexpr Rgba kLeftStepColour{0.2f, 0.4f, 1.0f, 1.0f};   // blue outline
constexpr Rgba kRightStepColour{1.0f, 0.5f, 0.1f, 1.0f};  // orange outline
constexpr Rgba kPersonColour{0.8f, 0.2f, 0.2f, 0.6f};     // translucent red
constexpr Rgba kPredictionColour{0.8f, 0.2f, 0.2f, 1.0f};
constexpr Rgba kIdColour{1.0f, 1.0f, 1.0f, 1.0f};

// DiagnosticStatus levels (diagnostic_msgs/DiagnosticStatus constants).
constexpr std::uint8_t kOk = diagnostic_msgs::msg::DiagnosticStatus_Constants::OK;
constexpr std::uint8_t kWarn = diagnostic_msgs::msg::DiagnosticStatus_Constants::WARN;
constexpr std::uint8_t kError = diagnostic_msgs::msg::DiagnosticStatus_Constants::ERROR;
constexpr std::uint8_t kStale = diagnostic_msgs::msg::DiagnosticStatus_Constants::STALE;

std_msgs::msg::ColorRGBA colour(const Rgba& c) {
  std_msgs::msg::ColorRGBA out;
  out.r(c.r);
  out.g(c.g);
  out.b(c.b);
  out.a(c.a);
  return out;
}

geometry_msgs::msg::Quaternion yaw_quaternion(double yaw) {
  geometry_msgs::msg::Quaternion q;
  q.x(0.0);
  q.y(0.0);
  q.z(std::sin(0.5 * yaw));
  q.w(std::cos(0.5 * yaw));
  return q;
}

geometry_msgs::msg::Point point(double x, double y, double z) {
  geometry_msgs::msg::Point p;
  p.x(x);
  p.y(y);
  p.z(z);
  return p;
}

std_msgs::msg::Header header(const MessageOptions& options, const builtin_interfaces::msg::Time& stamp) {
  std_msgs::msg::Header h;
  h.stamp(stamp);
  h.frame_id(options.frame_id);
  return h;
}

// A marker with the fields every marker of the bridge shares: ADD, identity
// orientation, lifetime 0 (until replaced or deleted).
vm::Marker marker(const std_msgs::msg::Header& h, const char* ns, std::int32_t id, std::int32_t type) {
  vm::Marker m;
  m.header(h);
  m.ns(ns);
  m.id(id);
  m.type(type);
  m.action(vm::Marker_Constants::ADD);
  m.pose().orientation().w(1.0);
  return m;
}

vm::Marker delete_all(const std_msgs::msg::Header& h) {
  vm::Marker m;
  m.header(h);
  m.action(vm::Marker_Constants::DELETEALL);
  m.pose().orientation().w(1.0);
  return m;
}

// Marker ids are int32; person ids are uint32: the top half wraps.
std::int32_t marker_id(std::uint64_t id) {
  return static_cast<std::int32_t>(id % static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max()));
}

template <class T>
std::string text(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

dm::KeyValue key_value(const std::string& key, const std::string& value) {
  dm::KeyValue kv;
  kv.key(key);
  kv.value(value);
  return kv;
}

}  // namespace

builtin_interfaces::msg::Time to_ros_time(double seconds) {
  builtin_interfaces::msg::Time t;
  if (!std::isfinite(seconds)) return t;
  constexpr double kMin = static_cast<double>(std::numeric_limits<std::int32_t>::min());
  constexpr double kMax = static_cast<double>(std::numeric_limits<std::int32_t>::max());
  if (seconds <= kMin) {
    t.sec(std::numeric_limits<std::int32_t>::min());
    return t;
  }
  if (seconds >= kMax) {
    t.sec(std::numeric_limits<std::int32_t>::max());
    return t;
  }
  std::int64_t sec = static_cast<std::int64_t>(std::floor(seconds));
  std::int64_t nanos = std::llround((seconds - static_cast<double>(sec)) * kNanosPerSecond);
  if (nanos >= kNanosPerSecondInt) {  // rounding reached the next second
    sec += 1;
    nanos -= kNanosPerSecondInt;
  }
  if (sec > std::numeric_limits<std::int32_t>::max()) {
    sec = std::numeric_limits<std::int32_t>::max();
    nanos = 0;
  }
  t.sec(static_cast<std::int32_t>(sec));
  t.nanosec(static_cast<std::uint32_t>(nanos));
  return t;
}

double from_ros_time(const builtin_interfaces::msg::Time& t) {
  return static_cast<double>(t.sec()) + static_cast<double>(t.nanosec()) / kNanosPerSecond;
}

std::optional<safewalk::WalkGoal> goal_from_pose(const geometry_msgs::msg::PoseStamped& pose,
                                                 const MessageOptions& options, std::uint64_t seq, std::string* why) {
  const std::string& frame = pose.header().frame_id();
  if (frame != options.frame_id) {
    if (why != nullptr) {
      *why = "goal pose in frame '" + frame + "', not in '" + options.frame_id + "' (--frame-id): refused";
    }
    return std::nullopt;
  }
  const double x = pose.pose().position().x();
  const double y = pose.pose().position().y();
  if (!std::isfinite(x) || !std::isfinite(y)) {
    if (why != nullptr) *why = "goal pose position (" + text(x) + ", " + text(y) + ") is not finite: refused";
    return std::nullopt;
  }
  safewalk::WalkGoal goal;
  goal.robot_id(options.robot_id);
  goal.seq(seq);
  goal.mode(safewalk::GOAL_POSITION);
  goal.position().x(x);
  goal.position().y(y);
  goal.max_speed(options.max_speed);
  return goal;
}

nav_msgs::msg::Path com_path(const safewalk::WalkPlan& plan, const MessageOptions& options) {
  nav_msgs::msg::Path path;
  path.header(header(options, to_ros_time(plan.stamp())));
  double yaw = plan.footsteps().empty() ? 0.0 : plan.footsteps().front().theta();
  path.poses().reserve(plan.samples().size());
  for (const safewalk::PlanSample& s : plan.samples()) {
    const double vx = s.com_velocity().x(), vy = s.com_velocity().y();
    if (std::hypot(vx, vy) > kHeadingMinSpeed) yaw = std::atan2(vy, vx);
    geometry_msgs::msg::PoseStamped p;
    p.header(header(options, to_ros_time(s.time())));
    p.pose().position(point(s.com().x(), s.com().y(), 0.0));
    p.pose().orientation(yaw_quaternion(yaw));
    path.poses().push_back(std::move(p));
  }
  return path;
}

std::string com_frame(const MessageOptions& options) { return options.robot_id + "/com"; }

tf2_msgs::msg::TFMessage com_transform(const safewalk::WalkPlan& plan, const MessageOptions& options) {
  tf2_msgs::msg::TFMessage out;
  if (plan.samples().empty()) return out;
  const safewalk::PlanSample& now = plan.samples().front();
  geometry_msgs::msg::TransformStamped t;
  t.header(header(options, to_ros_time(plan.stamp())));
  t.child_frame_id(com_frame(options));
  t.transform().translation().x(now.com().x());
  t.transform().translation().y(now.com().y());
  t.transform().translation().z(0.0);
  t.transform().rotation(yaw_quaternion(plan.footsteps().empty() ? 0.0 : plan.footsteps().front().theta()));
  out.transforms().push_back(std::move(t));
  return out;
}

vm::MarkerArray footstep_markers(const safewalk::WalkPlan& plan, const MessageOptions& options) {
  vm::MarkerArray out;
  const std_msgs::msg::Header h = header(options, to_ros_time(plan.stamp()));
  out.markers().push_back(delete_all(h));
  const double hl = 0.5 * options.foot_length, hw = 0.5 * options.foot_width;
  for (std::size_t i = 0; i < plan.footsteps().size(); ++i) {
    const safewalk::Footstep& f = plan.footsteps()[i];
    const bool support = i == 0;
    vm::Marker m = marker(h, support ? kSupportNs : kStepsNs, static_cast<std::int32_t>(i),
                          support ? vm::Marker_Constants::CUBE : vm::Marker_Constants::LINE_STRIP);
    m.pose().position(point(f.position().x(), f.position().y(), support ? 0.5 * kFootThickness : 0.0));
    m.pose().orientation(yaw_quaternion(f.theta()));
    if (support) {
      m.scale().x(options.foot_length);
      m.scale().y(options.foot_width);
      m.scale().z(kFootThickness);
      m.color(colour(kSupportColour));
    } else {
      m.scale().x(kStepLineWidth);  // LINE_STRIP: scale.x is the line width
      m.color(colour(f.side() == safewalk::SIDE_LEFT ? kLeftStepColour : kRightStepColour));
      // The outline in the foot's frame, closed.
      m.points() = {point(hl, hw, 0.0), point(-hl, hw, 0.0), point(-hl, -hw, 0.0), point(hl, -hw, 0.0),
                    point(hl, hw, 0.0)};
    }
    out.markers().push_back(std::move(m));
  }
  return out;
}

vm::MarkerArray people_markers(const safewalk::CrowdObservation* crowd, const safewalk::WalkPlan& plan,
                               const MessageOptions& options) {
  vm::MarkerArray out;
  const std_msgs::msg::Header h = header(options, to_ros_time(plan.stamp()));
  out.markers().push_back(delete_all(h));
  if (crowd == nullptr) return out;
  for (const safewalk::Person& p : crowd->people()) {
    const double r = p.radius() > 0.0 ? p.radius() : options.person_radius;
    const std::int32_t id = marker_id(p.id());
    vm::Marker body = marker(h, kPeopleNs, id, vm::Marker_Constants::CYLINDER);
    body.pose().position(point(p.position().x(), p.position().y(), 0.5 * kPersonHeight));
    body.scale().x(2.0 * r);
    body.scale().y(2.0 * r);
    body.scale().z(kPersonHeight);
    body.color(colour(kPersonColour));

    vm::Marker track = marker(h, kPredictionsNs, id, vm::Marker_Constants::LINE_STRIP);
    track.scale().x(kPredictionLineWidth);
    track.color(colour(kPredictionColour));
    track.points().reserve(plan.samples().size());
    for (const safewalk::PlanSample& s : plan.samples()) {
      const double dt = s.time() - crowd->stamp();
      track.points().push_back(
          point(p.position().x() + dt * p.velocity().x(), p.position().y() + dt * p.velocity().y(), 0.0));
    }

    vm::Marker label = marker(h, kPeopleIdsNs, id, vm::Marker_Constants::TEXT_VIEW_FACING);
    label.pose().position(point(p.position().x(), p.position().y(), kPersonHeight + kIdTextLift));
    label.scale().z(kIdTextHeight);  // TEXT_VIEW_FACING: scale.z is the text height
    label.color(colour(kIdColour));
    label.text(std::to_string(p.id()));

    out.markers().push_back(std::move(body));
    out.markers().push_back(std::move(track));
    out.markers().push_back(std::move(label));
  }
  return out;
}

std::uint8_t diagnostic_level(const safewalk::WalkPlan& plan) {
  std::uint8_t level = kOk;
  switch (plan.status()) {
    case safewalk::PLAN_WALKING:
    case safewalk::PLAN_STOPPING:
    case safewalk::PLAN_NO_GOAL:
    case safewalk::PLAN_GOAL_REACHED:
      level = kOk;
      break;
    case safewalk::PLAN_EMERGENCY_STOP:
    case safewalk::PLAN_COLLISION_MITIGATION:
    case safewalk::PLAN_INVALID_INPUT:
      level = kWarn;
      break;
    case safewalk::PLAN_SOLVER_FAILURE:
    default:
      level = kError;
      break;
  }
  if (plan.goal_fate() == safewalk::GOAL_REFUSED) level = std::max(level, kWarn);
  return level;
}

dm::DiagnosticArray diagnostics(const safewalk::WalkPlan* plan, const safewalk::ServerDiagnostics* server,
                                const BridgeCounters& bridge, const MessageOptions& options,
                                const builtin_interfaces::msg::Time& stamp) {
  dm::DiagnosticArray out;
  out.header(header(options, stamp));

  dm::DiagnosticStatus planner;
  planner.name("safewalk/" + options.robot_id);
  planner.hardware_id(options.robot_id);
  if (plan == nullptr) {
    planner.level(kStale);
    planner.message("no plan received yet");
  } else {
    planner.level(diagnostic_level(*plan));
    planner.message(plan->message());
    auto& v = planner.values();
    v.push_back(key_value("status", client::to_string(plan->status())));
    v.push_back(key_value("solve_ms", text(plan->stats().solve_ms())));
    v.push_back(key_value("iterations", text(plan->stats().iterations())));
    v.push_back(key_value("collision_delay", text(plan->collision_delay())));
    v.push_back(key_value("goal_seq", text(plan->goal_seq())));
    v.push_back(key_value("goal_fate", client::to_string(plan->goal_fate())));
    v.push_back(key_value("goal_message", plan->goal_message()));
    v.push_back(key_value("strategy", plan->strategy()));
    v.push_back(key_value("state_seq", text(plan->state_seq())));
    v.push_back(key_value("tau", text(plan->tau())));
    const safewalk::SqpStats& sqp = plan->sqp();
    v.push_back(key_value("sqp_method", sqp.method()));
    v.push_back(key_value("sqp_newton_iterations", text(sqp.newton_iterations())));
    v.push_back(key_value("sqp_first_feasible_iteration", text(sqp.first_feasible_iteration())));
    v.push_back(key_value("sqp_relaxed", sqp.relaxed() ? "true" : "false"));
    v.push_back(key_value("sqp_factorizations", text(sqp.factorizations())));
    v.push_back(key_value("sqp_factorization_lower_bound", text(sqp.factorization_lower_bound())));
    v.push_back(key_value("sqp_termination", sqp.termination()));
  }
  if (server != nullptr) {
    auto& v = planner.values();
    v.push_back(key_value("server_version", server->version()));
    v.push_back(key_value("plans", text(server->plans())));
    v.push_back(key_value("inputs_skipped", text(server->inputs_skipped())));
    v.push_back(key_value("states_refused", text(server->states_refused())));
    v.push_back(key_value("goals_refused", text(server->goals_refused())));
    v.push_back(key_value("crowds_refused", text(server->crowds_refused())));
    v.push_back(key_value("solve_ms_p50", text(server->solve_ms_p50())));
    v.push_back(key_value("solve_ms_p99", text(server->solve_ms_p99())));
  }
  out.status().push_back(std::move(planner));

  dm::DiagnosticStatus own;
  own.name("safewalk/" + options.robot_id + "/ros2_bridge");
  own.hardware_id(options.robot_id);
  own.level(bridge.last_refusal.empty() ? kOk : kWarn);
  own.message(bridge.last_refusal);
  own.values().push_back(key_value("frame_id", options.frame_id));
  own.values().push_back(key_value("goals_forwarded", text(bridge.goals_forwarded)));
  own.values().push_back(key_value("goals_refused", text(bridge.goals_refused)));
  out.status().push_back(std::move(own));
  return out;
}

}  // namespace safewalk::ros2_bridge
