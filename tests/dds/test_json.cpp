// safewalk::client::from_json: the exact inverse of to_json for every wire
// type (round trips through JSON text, edge values included), and strict:
// unknown, missing and mistyped fields, unknown enum names and out-of-range
// integers are refused with the field's path in the message.
#include "dds_test_support.hpp"
#include "safewalk/client/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace client = safewalk::client;
using nlohmann::json;

namespace {

constexpr std::uint64_t kMaxU64 = std::numeric_limits<std::uint64_t>::max();
constexpr std::uint32_t kMaxU32 = std::numeric_limits<std::uint32_t>::max();

// to_json, through text (what a pipe carries), back with from_json.
template <class T>
T round_trip(const T& value, const std::string& path = "x") {
  const std::string text = client::to_json(value).dump();
  return client::from_json<T>(json::parse(text), path);
}

// The message from_json<T> throws for `j`; "" when it accepts it.
template <class T>
std::string refusal(const json& j, const std::string& path) {
  try {
    (void)client::from_json<T>(j, path);
  } catch (const client::JsonError& e) {
    return e.what();
  }
  return "";
}

safewalk::ServerDiagnostics sample_diagnostics() {
  safewalk::ServerDiagnostics d;
  d.robot_id("robot-7");
  d.seq(kMaxU64);
  d.version("1.2.3-dirty");
  d.wire_version(safewalk::WIRE_VERSION);
  d.strategy("mitigation");
  d.uptime(12345.678);
  d.plans(kMaxU64 - 1);
  d.states(3);
  d.states_refused(1);
  d.goals(2);
  d.goals_refused(0);
  d.crowds(40);
  d.crowds_refused(4);
  d.inputs_skipped(5);
  d.solver_failures(6);
  d.window(10.0);
  d.window_plans(kMaxU32);
  d.solve_ms_p50(1.25);
  d.solve_ms_p99(-0.0);
  d.solve_ms_max(1e-300);
  d.last_status(safewalk::PLAN_GOAL_REACHED);
  d.last_message("quote \" backslash \\ newline \n unicode \xc3\xa9");
  return d;
}

}  // namespace

TEST(dds_json, EveryTypeRoundTrips) {
  const auto plan = safewalk::test::sample_plan(kMaxU64);
  EXPECT_EQ(round_trip(plan), plan);
  EXPECT_EQ(round_trip(plan.samples()[3]), plan.samples()[3]);
  EXPECT_EQ(round_trip(plan.footsteps()[1]), plan.footsteps()[1]);
  EXPECT_EQ(round_trip(plan.stats()), plan.stats());
  EXPECT_EQ(round_trip(plan.sqp()), plan.sqp());
  EXPECT_EQ(round_trip(plan.samples()[2].cop()), plan.samples()[2].cop());

  auto state = safewalk::test::standing_state("robot", 0);
  state.com().x(-1e308);
  state.com_velocity().y(5e-324);  // the smallest subnormal
  state.support().side(safewalk::SIDE_RIGHT);
  state.step_elapsed(0.1 + 0.2);   // not representable in short decimal
  EXPECT_EQ(round_trip(state), state);

  auto crowd = safewalk::test::crowd_of("", kMaxU64, 3);
  crowd.people()[2].id(kMaxU32);
  EXPECT_EQ(round_trip(crowd), crowd);
  EXPECT_EQ(round_trip(crowd.people()[2]), crowd.people()[2]);
  EXPECT_EQ(round_trip(safewalk::test::crowd_of("r", 1, 0)), safewalk::test::crowd_of("r", 1, 0));

  for (const auto mode : {safewalk::GOAL_VELOCITY, safewalk::GOAL_POSITION, safewalk::GOAL_STOP}) {
    auto goal = safewalk::test::velocity_goal("robot", 9, -0.25);
    goal.mode(mode);
    goal.position().x(3.0);
    goal.max_speed(0.4);
    EXPECT_EQ(round_trip(goal), goal);
  }

  const auto diagnostics = sample_diagnostics();
  EXPECT_EQ(round_trip(diagnostics), diagnostics);
}

TEST(dds_json, EveryEnumValueRoundTrips) {
  auto plan = safewalk::test::sample_plan(1);
  for (unsigned s = safewalk::PLAN_WALKING; s <= safewalk::PLAN_GOAL_REACHED; ++s) {
    plan.status(static_cast<safewalk::PlanStatus>(s));
    EXPECT_EQ(round_trip(plan).status(), plan.status()) << s;
  }
  for (unsigned f = safewalk::GOAL_NONE; f <= safewalk::GOAL_REFUSED; ++f) {
    plan.goal_fate(static_cast<safewalk::GoalFate>(f));
    EXPECT_EQ(round_trip(plan).goal_fate(), plan.goal_fate()) << f;
  }
  plan.collision_delay(std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(round_trip(plan).collision_delay(), plan.collision_delay());
}

TEST(dds_json, NullReadsAsNaNForThePlannerToRefuse) {
  auto state = safewalk::test::standing_state("robot", 4);
  state.com().x(std::nan(""));
  state.stamp(std::numeric_limits<double>::infinity());
  const json j = client::to_json(state);
  EXPECT_TRUE(j["com"]["x"].is_null());
  EXPECT_TRUE(j["stamp"].is_null());
  const auto back = client::from_json<safewalk::RobotState>(j, "state");
  EXPECT_TRUE(std::isnan(back.com().x()));
  EXPECT_TRUE(std::isnan(back.stamp()));  // +-inf prints as null: it reads back as NaN
  EXPECT_EQ(back.com().y(), state.com().y());
  EXPECT_EQ(back.support(), state.support());
}

TEST(dds_json, IntegersAreReadAsIntegersOnly) {
  json goal = client::to_json(safewalk::test::velocity_goal("robot", 1, 0.3));
  goal["velocity"]["x"] = 1;  // an integer is a number
  EXPECT_EQ(client::from_json<safewalk::WalkGoal>(goal, "goal").velocity().x(), 1.0);
  goal["seq"] = kMaxU64;
  EXPECT_EQ(client::from_json<safewalk::WalkGoal>(goal, "goal").seq(), kMaxU64);
}

TEST(dds_json, RefusalsNameTheFieldPath) {
  const json goal = client::to_json(safewalk::test::velocity_goal("robot", 1, 0.3));
  auto with = [&](const json::json_pointer& where, const json& value) {
    json j = goal;
    j[where] = value;
    return refusal<safewalk::WalkGoal>(j, "goal");
  };
  EXPECT_EQ(refusal<safewalk::WalkGoal>(goal, "goal"), "");
  EXPECT_EQ(with("/velocity/x"_json_pointer, "fast"), R"(goal.velocity.x: expected a number, got "fast")");
  EXPECT_EQ(with("/velocity/x"_json_pointer, true), "goal.velocity.x: expected a number, got true");
  EXPECT_EQ(with("/velocity"_json_pointer, json::array({1, 2})), "goal.velocity: expected an object, got an array");
  EXPECT_EQ(with("/seq"_json_pointer, -1),
            "goal.seq: expected an integer in [0, 18446744073709551615], got -1");
  EXPECT_EQ(with("/seq"_json_pointer, 1.5), "goal.seq: expected an integer in [0, 18446744073709551615], got 1.5");
  EXPECT_EQ(with("/robot_id"_json_pointer, 7), "goal.robot_id: expected a string, got 7");
  EXPECT_EQ(with("/mode"_json_pointer, "GOAL_RUN"),
            R"(goal.mode: expected one of GOAL_VELOCITY, GOAL_POSITION, GOAL_STOP, got "GOAL_RUN")");
  EXPECT_EQ(with("/mode"_json_pointer, 0),
            "goal.mode: expected one of GOAL_VELOCITY, GOAL_POSITION, GOAL_STOP, got 0");
  EXPECT_EQ(with("/velocity/z"_json_pointer, 0.0), "goal.velocity: unknown field 'z'");
  EXPECT_EQ(with("/velocty"_json_pointer, json::object()), "goal: unknown field 'velocty'");

  json missing = goal;
  missing.erase("max_speed");
  EXPECT_EQ(refusal<safewalk::WalkGoal>(missing, "goal"), "goal: missing field 'max_speed'");
  missing = goal;
  missing.erase("robot_id");
  EXPECT_EQ(refusal<safewalk::WalkGoal>(missing, "goal"), "goal: missing field 'robot_id'");
  EXPECT_EQ(refusal<safewalk::WalkGoal>(json("goal"), "goal"), R"(goal: expected an object, got "goal")");

  // Beyond 2^64 the JSON number is a float: still refused, the value shown.
  const std::string too_big = refusal<safewalk::WalkGoal>(
      json::parse(R"({"robot_id":"r","seq":18446744073709551616,"mode":"GOAL_STOP","velocity":{"x":0,"y":0},)"
                  R"("position":{"x":0,"y":0},"max_speed":0})"),
      "goal");
  EXPECT_EQ(too_big.rfind("goal.seq: expected an integer in [0, 18446744073709551615], got 1.8446744073709552e+19", 0),
            0u)
      << too_big;
}

TEST(dds_json, RefusalsInsideSequencesAndNarrowIntegers) {
  json crowd = client::to_json(safewalk::test::crowd_of("robot", 2, 3));
  crowd["people"][2]["radius"] = "big";
  EXPECT_EQ(refusal<safewalk::CrowdObservation>(crowd, "crowd"),
            R"(crowd.people[2].radius: expected a number, got "big")");
  crowd = client::to_json(safewalk::test::crowd_of("robot", 2, 3));
  crowd["people"][1]["id"] = 4294967296;  // 2^32
  EXPECT_EQ(refusal<safewalk::CrowdObservation>(crowd, "crowd"),
            "crowd.people[1].id: expected an integer in [0, 4294967295], got 4294967296");
  crowd["people"] = json::object();
  EXPECT_EQ(refusal<safewalk::CrowdObservation>(crowd, "crowd"), "crowd.people: expected an array, got an object");

  json plan = client::to_json(safewalk::test::sample_plan(3));
  plan["footsteps"][1]["side"] = "UNKNOWN(7)";  // what to_json prints for an out-of-range enum
  EXPECT_EQ(refusal<safewalk::WalkPlan>(plan, "plan"),
            R"x(plan.footsteps[1].side: expected one of SIDE_LEFT, SIDE_RIGHT, got "UNKNOWN(7)")x");
  plan = client::to_json(safewalk::test::sample_plan(3));
  plan["collision_delay"] = 2147483648;  // 2^31
  EXPECT_EQ(refusal<safewalk::WalkPlan>(plan, "plan"),
            "plan.collision_delay: expected an integer in [-2147483648, 2147483647], got 2147483648");
  plan["collision_delay"] = json::parse("2147483648");  // parsed: an unsigned JSON integer
  EXPECT_EQ(refusal<safewalk::WalkPlan>(plan, "plan"),
            "plan.collision_delay: expected an integer in [-2147483648, 2147483647], got 2147483648");
  plan["collision_delay"] = json::parse("-2147483649");
  EXPECT_EQ(refusal<safewalk::WalkPlan>(plan, "plan"),
            "plan.collision_delay: expected an integer in [-2147483648, 2147483647], got -2147483649");
  plan["collision_delay"] = -1;
  EXPECT_EQ(refusal<safewalk::WalkPlan>(plan, "plan"), "");
  plan["stats"]["levels"] = -3;
  EXPECT_EQ(refusal<safewalk::WalkPlan>(plan, "plan"),
            "plan.stats.levels: expected an integer in [0, 4294967295], got -3");

  json diagnostics = client::to_json(sample_diagnostics());
  diagnostics["last_status"] = "PLAN_RUNNING";
  const std::string message = refusal<safewalk::ServerDiagnostics>(diagnostics, "diagnostics");
  EXPECT_EQ(message.rfind("diagnostics.last_status: expected one of PLAN_WALKING, ", 0), 0u) << message;
  EXPECT_NE(message.find("PLAN_GOAL_REACHED, got \"PLAN_RUNNING\""), std::string::npos) << message;
}

TEST(dds_json, LongValuesAreShortenedInMessages) {
  json state = client::to_json(safewalk::test::standing_state("robot", 1));
  state["stamp"] = std::string(1000, 'a');
  const std::string message = refusal<safewalk::RobotState>(state, "state");
  EXPECT_EQ(message.rfind("state.stamp: expected a number, got \"aaaa", 0), 0u) << message;
  EXPECT_LT(message.size(), 120u);
}
