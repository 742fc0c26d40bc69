// examples/json/walk.py (a Python robot talking to safewalk-server through
// safewalk-bridge) walks config/scenarios/demo.yaml to the same outcome as
// safewalk-sim: both integrate the same plans with the same plant, so the
// same number of plans and the same final CoM, distance and mean speed
// (to 1e-6 m; they agree to the last bits when the arithmetic is the same).
#include "bridge_test_support.hpp"

#include <gtest/gtest.h>

#include <string>

using nlohmann::json;
using safewalk::test::run_shell;

namespace {

constexpr double kSameRun = 1e-6;  // m, m/s: two integrations of the same plans

std::string demo() { return std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/demo.yaml"; }

}  // namespace

TEST(dds_json_walk, PythonRobotWalksTheDemoLikeTheSimulator) {
  const int domain = safewalk::test::private_domain_id(0);
  const std::string d = std::to_string(domain);

  json sim;  // the last line of the sim's run log
  {
    safewalk::test::ServerProcess server(domain);
    const std::string log = safewalk::test::scratch_file("demo.jsonl");
    const auto r = run_shell(std::string(SAFEWALK_SIM_BIN) + " --scenario '" + demo() + "' --domain " + d +
                             " --log '" + log + "'");
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_EQ(server.stop(), 0);
    std::ifstream in(log);
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    sim = json::parse(last);
    ASSERT_EQ(sim["type"], "summary");
  }

  json walk;
  {
    safewalk::test::ServerProcess server(domain);  // a fresh server: the same start
    const auto r = run_shell("'" + std::string(SAFEWALK_PYTHON) + "' '" + SAFEWALK_SOURCE_DIR +
                             "/examples/json/walk.py' --json --scenario '" + demo() + "' --domain " + d +
                             " --bin '" + SAFEWALK_BIN_DIR + "'");
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_EQ(server.stop(), 0);
    walk = json::parse(r.out);
  }

  EXPECT_EQ(sim["states_sent"], 200);
  EXPECT_EQ(walk["states_sent"], sim["states_sent"]);
  EXPECT_EQ(walk["plans_received"], sim["plans_received"]);
  EXPECT_EQ(walk["end_time"].get<double>(), 20.0);
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_NEAR(walk["final_com"][axis].get<double>(), sim["final_com"][axis].get<double>(), kSameRun) << axis;
    EXPECT_NEAR(walk["final_com_vel"][axis].get<double>(), sim["final_com_vel"][axis].get<double>(), kSameRun)
        << axis;
  }
  EXPECT_NEAR(walk["distance"].get<double>(), sim["distance"].get<double>(), kSameRun);
  EXPECT_NEAR(walk["mean_speed_after_3s"].get<double>(), sim["mean_speed_after_3s"].get<double>(), kSameRun);
  // It walked: about 0.3 m/s for 20 s.
  EXPECT_GT(walk["final_com"][0].get<double>(), 5.0);
}
