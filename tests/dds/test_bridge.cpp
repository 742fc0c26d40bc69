// safewalk-bridge against the real safewalk-server on a private domain: JSON
// lines in, DDS out, every state answered by its plan (safewalk-listen's
// format) before the next line is read; refused lines give one error line
// naming the line and the field, and the bridge goes on; no server and no
// plan are error lines too; a bad command line exits 2.
#include "bridge_test_support.hpp"
#include "safewalk/client/json.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

using nlohmann::json;
using safewalk::test::json_lines;
using safewalk::test::run_shell;

namespace {

std::string bridge(const std::string& args, const std::vector<std::string>& input) {
  const std::string file = safewalk::test::scratch_file("bridge-in-" + std::to_string(input.size()) + ".jsonl");
  std::ofstream out(file);
  for (const auto& line : input) out << line << '\n';
  out.close();
  return std::string(SAFEWALK_BRIDGE_BIN) + " " + args + " < '" + file + "'";
}

const char* const kGoal =
    R"({"goal": {"seq": 1, "mode": "GOAL_VELOCITY", "velocity": {"x": 0.3, "y": 0}, "position": {"x": 0, "y": 0}, "max_speed": 0}})";
const char* const kCrowd =
    R"({"crowd": {"seq": 1, "stamp": 0, "position_uncertainty": -1, "velocity_uncertainty": -1, "people": []}})";

// State `seq` of the robot standing on its left foot (robot_id left out).
std::string state_line(int seq, const std::string& com_x = "0") {
  return R"({"state": {"seq": )" + std::to_string(seq) + R"(, "stamp": )" + std::to_string(0.1 * seq) +
         R"(, "com": {"x": )" + com_x +
         R"(, "y": 0}, "com_velocity": {"x": 0, "y": 0}, "com_acceleration": {"x": 0, "y": 0}, )"
         R"("support": {"position": {"x": 0, "y": 0}, "theta": 0, "side": "SIDE_LEFT", "start_time": 0, )"
         R"("duration": 0.8}, "step_elapsed": )" +
         std::to_string(0.1 * seq) + "}}";
}

bool is_error(const json& line, long n, const std::string& fragment) {
  return line.contains("error") && line.size() == 2 && line["line"] == n &&
         line["error"].get<std::string>().find(fragment) != std::string::npos;
}

}  // namespace

TEST(dds_bridge, AnswersEveryStateInOrderAndRefusesBadLines) {
  const int domain = safewalk::test::private_domain_id(0);
  safewalk::test::ServerProcess server(domain);
  const auto r = run_shell(bridge("--domain " + std::to_string(domain),
                                  {
                                      kGoal,                                           // 1
                                      kCrowd,                                          // 2
                                      state_line(0),                                   // 3
                                      R"({"goal": {"seq": 2, "mode": "GOAL_VELOCITY", "velocity": {"x": "fast", "y": 0}, "position": {"x": 0, "y": 0}, "max_speed": 0}})",  // 4
                                      "not json",                                      // 5
                                      "",                                              // 6: skipped
                                      R"({"walk": 1})",                                // 7
                                      std::string("{\"goal\": 1, \"state\": 2}"),      // 8
                                      state_line(1, "null"),                           // 9: NaN, refused by the planner
                                      R"({"crowd": {"seq": -2, "stamp": 0, "position_uncertainty": -1, "velocity_uncertainty": -1, "people": []}})",  // 10
                                      state_line(2),                                   // 11
                                  }));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(server.stop(), 0) << server.output();
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 8u) << r.out << r.err;

  // Line 3 answered first: before line 4 was read.
  const json& first = lines[0];
  EXPECT_EQ(first["state_seq"], 0u);
  EXPECT_EQ(first["robot_id"], "robot");  // --robot-id's default filled in
  EXPECT_EQ(first["status"], "PLAN_WALKING") << first["message"];
  EXPECT_EQ(first["goal_seq"], 1u);
  EXPECT_EQ(first["goal_fate"], "GOAL_ACCEPTED");
  // Exactly safewalk-listen's format: every field, read back strictly.
  const auto plan = safewalk::client::from_json<safewalk::WalkPlan>(first, "plan");
  EXPECT_EQ(safewalk::client::to_json(plan), first);
  ASSERT_FALSE(plan.samples().empty());
  EXPECT_EQ(plan.samples()[0].com().x(), 0.0);

  EXPECT_TRUE(is_error(lines[1], 4, R"(goal.velocity.x: expected a number, got "fast")")) << lines[1];
  EXPECT_TRUE(is_error(lines[2], 5, "not JSON")) << lines[2];
  EXPECT_TRUE(is_error(lines[3], 7, "unknown key 'walk'")) << lines[3];
  EXPECT_TRUE(is_error(lines[4], 8, "one key")) << lines[4];
  EXPECT_EQ(lines[5]["state_seq"], 1u);
  EXPECT_EQ(lines[5]["status"], "PLAN_INVALID_INPUT");
  EXPECT_NE(lines[5]["message"].get<std::string>().find("state.com.x"), std::string::npos) << lines[5];
  EXPECT_TRUE(is_error(lines[6], 10, "crowd.seq: expected an integer in [0, 18446744073709551615], got -2"))
      << lines[6];
  // The refused goal left the first in force; the valid state plans normally.
  EXPECT_EQ(lines[7]["state_seq"], 2u);
  EXPECT_EQ(lines[7]["status"], "PLAN_WALKING") << lines[7]["message"];
  EXPECT_EQ(lines[7]["goal_seq"], 1u);
}

TEST(dds_bridge, NoServerAndNoPlanAreErrorLinesAndTheBridgeGoesOn) {
  const int domain = safewalk::test::private_domain_id(1);
  const std::string d = std::to_string(domain);
  {
    const auto r = run_shell(bridge("--domain " + d + " --discovery-timeout 0.5", {kGoal, state_line(0)}));
    EXPECT_EQ(r.status, 0) << r.err;
    const auto lines = json_lines(r.out);
    ASSERT_EQ(lines.size(), 2u) << r.out;
    EXPECT_TRUE(is_error(lines[0], 1, "no safewalk-server reads safewalk/goal on domain " + d)) << lines[0];
    EXPECT_TRUE(is_error(lines[1], 2, "no safewalk-server reads safewalk/robot_state")) << lines[1];
  }
  // A server of another robot id reads the states but does not answer them.
  safewalk::test::ServerProcess server(domain);
  const auto r = run_shell(bridge("--domain " + d + " --robot-id someone-else --timeout 0.5", {state_line(0)}));
  EXPECT_EQ(r.status, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 1u) << r.out;
  EXPECT_TRUE(is_error(lines[0], 1, "no plan for state 0 within 0.5")) << lines[0];
  EXPECT_EQ(server.stop(), 0);
}

TEST(dds_bridge, BadCommandLineExits2AndVersionExits0) {
  const std::string bin = SAFEWALK_BRIDGE_BIN;
  for (const char* args : {"--timeout 0", "--timeout x", "--domain 233", "--discovery-timeout -1", "--frobnicate"}) {
    const auto r = run_shell(bin + " " + args + " < /dev/null");
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  const auto v = run_shell(bin + " --version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out.rfind("safewalk-bridge ", 0), 0u) << v.out;
}
