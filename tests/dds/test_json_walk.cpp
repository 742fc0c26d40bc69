// examples/json/walk.py (a Python robot talking to safewalk-server through
// safewalk-bridge) walks config/scenarios/demo.yaml to the same outcome as
// safewalk-sim: both integrate the same plans with the same plant, so the
// same number of plans and the same final CoM, distance and mean speed
// (to 1e-6 m; they agree to the last bits when the arithmetic is the same);
// and the crowd scenario's first 4 s, with people walking. safewalk-sim
// --print-scenario (what walk.py reads) is in the bridge's schema.
#include "bridge_test_support.hpp"
#include "safewalk/client/json.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

using nlohmann::json;
using safewalk::test::run_shell;

namespace {

constexpr double kSameRun = 1e-6;  // m, m/s: two integrations of the same plans

std::string scenario_file(const std::string& name) {
  return std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
}

struct Runs {
  json sim;   // the last line of the sim's run log (its summary)
  json walk;  // walk.py --json
};

// The scenario walked by safewalk-sim, then by walk.py, each against a fresh
// server on this process's private domain (the same start).
Runs walk_both(const std::string& scenario, const std::string& extra_args) {
  const int domain = safewalk::test::private_domain_id(0);
  const std::string d = std::to_string(domain);
  Runs runs;
  {
    safewalk::test::ServerProcess server(domain);
    const std::string log = safewalk::test::scratch_file(scenario + ".jsonl");
    const auto r = run_shell(std::string(SAFEWALK_SIM_BIN) + " --scenario '" + scenario_file(scenario) +
                             "' --domain " + d + " --log '" + log + "' " + extra_args);
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_EQ(server.stop(), 0);
    std::ifstream in(log);
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    runs.sim = last.empty() ? json() : json::parse(last);
  }
  {
    safewalk::test::ServerProcess server(domain);
    const auto r = run_shell("'" + std::string(SAFEWALK_PYTHON) + "' '" + SAFEWALK_SOURCE_DIR +
                             "/examples/json/walk.py' --json --scenario '" + scenario_file(scenario) + "' --domain " +
                             d + " --bin '" + SAFEWALK_BIN_DIR + "' " + extra_args);
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_EQ(server.stop(), 0);
    runs.walk = r.status == 0 ? json::parse(r.out) : json();
  }
  return runs;
}

void expect_same_run(const Runs& runs) {
  const json& sim = runs.sim;
  const json& walk = runs.walk;
  ASSERT_TRUE(sim.is_object() && walk.is_object());
  ASSERT_EQ(sim["type"], "summary");
  EXPECT_EQ(walk["states_sent"], sim["states_sent"]);
  EXPECT_EQ(walk["plans_received"], sim["plans_received"]);
  for (int axis = 0; axis < 2; ++axis) {
    EXPECT_NEAR(walk["final_com"][axis].get<double>(), sim["final_com"][axis].get<double>(), kSameRun) << axis;
    EXPECT_NEAR(walk["final_com_vel"][axis].get<double>(), sim["final_com_vel"][axis].get<double>(), kSameRun)
        << axis;
  }
  EXPECT_NEAR(walk["distance"].get<double>(), sim["distance"].get<double>(), kSameRun);
  EXPECT_NEAR(walk["mean_speed_after_3s"].get<double>(), sim["mean_speed_after_3s"].get<double>(), kSameRun);
}

}  // namespace

TEST(dds_json_walk, PythonRobotWalksTheDemoLikeTheSimulator) {
  const Runs runs = walk_both("demo", "");
  expect_same_run(runs);
  EXPECT_EQ(runs.sim["states_sent"], 200);
  EXPECT_EQ(runs.walk["end_time"].get<double>(), 20.0);
  EXPECT_GT(runs.walk["final_com"][0].get<double>(), 5.0);  // it walked: about 0.3 m/s for 20 s
}

TEST(dds_json_walk, PythonRobotWalksTheCrowdLikeTheSimulator) {
  // People moving, perceived within range: the crowd lines carry them.
  const Runs runs = walk_both("crowd", "--duration 4");
  expect_same_run(runs);
  EXPECT_EQ(runs.sim["states_sent"], 40);
}

TEST(dds_json_walk, PrintScenarioIsTheResolvedScenarioInTheBridgesSchema) {
  const auto r = run_shell(std::string(SAFEWALK_SIM_BIN) + " --scenario '" + scenario_file("goal_5m") +
                           "' --print-scenario --duration 7 --robot-id r2");
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = json::parse(r.out);
  EXPECT_EQ(s["name"], "goal_5m");
  EXPECT_EQ(s["duration"].get<double>(), 7.0);  // --duration applies
  EXPECT_EQ(s["tau"].get<double>(), 0.1);
  EXPECT_EQ(s["map"], "");
  // The start state and the goals read back strictly as wire types.
  const auto start = safewalk::client::from_json<safewalk::RobotState>(s["start"], "start");
  EXPECT_EQ(start.robot_id(), "r2");
  EXPECT_EQ(start.seq(), 0u);
  EXPECT_EQ(start.support().start_time(), -start.step_elapsed());
  EXPECT_GT(start.support().duration(), 0.0);
  ASSERT_FALSE(s["goals"].empty());
  const auto goal = safewalk::client::from_json<safewalk::WalkGoal>(s["goals"][0]["goal"], "goal");
  EXPECT_EQ(goal.seq(), 1u);
  EXPECT_EQ(goal.mode(), safewalk::GOAL_POSITION);
  EXPECT_EQ(s["goals"][0]["t"].get<double>(), 0.0);

  const auto bad = run_shell(std::string(SAFEWALK_SIM_BIN) + " --scenario /nonexistent.yaml --print-scenario");
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(bad.err.rfind("safewalk-sim: /nonexistent.yaml", 0), 0u) << bad.err;
}
