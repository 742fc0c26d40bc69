// DDS Security end to end: real safewalk-server / safewalk-sim /
// safewalk-listen processes and in-process participants on private domains,
// with the credentials scripts/security-setup made once at build time
// (tests/security/CMakeLists.txt):
//   SAFEWALK_SECURITY_DIR        --robot-id a --robot-id b (server, listen, robot-a, sim-a, ...)
//   SAFEWALK_SECURITY_OTHER_DIR  the same made again: another CA
#include "../dds/dds_test_support.hpp"

#include "safewalk/client/node.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

using namespace std::chrono_literals;
namespace client = safewalk::client;
using safewalk::test::ChildProcess;

namespace {

constexpr auto kHandshake = 20s;       // generous bound on a secure match (handshakes take ~1 s)
constexpr auto kRefusalWindow = 4s;    // how long a refused participant must stay unmatched
constexpr auto kPlanWait = 10s;        // bound on one plan's arrival once matched
constexpr const char* kRobotA = "a";
constexpr const char* kRobotB = "b";
constexpr double kLegitSpeed = 0.3;    // m/s, the legitimate goal
constexpr double kForgedSpeed = 0.9;   // m/s, the intruder's goal
constexpr std::uint64_t kLegitGoalSeq = 1;
constexpr std::uint64_t kForgedGoalSeq = 99;

std::string role(const std::string& name) { return std::string(SAFEWALK_SECURITY_DIR) + "/" + name; }
std::string other_ca_role(const std::string& name) { return std::string(SAFEWALK_SECURITY_OTHER_DIR) + "/" + name; }

client::NodeOptions secure(const std::string& role_dir, const std::string& robot_id) {
  return client::NodeOptions{"", role_dir, robot_id};
}

// A secure safewalk-server for `robot_id` on `domain`.
std::unique_ptr<ChildProcess> start_server(int domain, const std::string& robot_id,
                                           const std::string& security = role("server")) {
  return std::make_unique<ChildProcess>(
      SAFEWALK_SERVER_BIN, std::vector<std::string>{"--domain", std::to_string(domain), "--robot-id", robot_id,
                                                    "--security", security, "--stats-period", "0"});
}

// One in-process robot participant: a state writer and a plan reader.
struct Robot {
  Robot(int domain, const client::NodeOptions& options) : node(domain, options), states(node), plans(node) {}
  client::Node node;
  client::Writer<safewalk::RobotState> states;
  client::Reader<safewalk::WalkPlan> plans;

  bool wait_for_server(std::chrono::seconds timeout) {
    return states.wait_for_match(timeout) && plans.wait_for_match(timeout);
  }
  std::optional<safewalk::WalkPlan> plan_for(const std::string& robot_id, std::uint64_t seq) {
    states.write(safewalk::test::standing_state(robot_id, seq));
    const auto deadline = std::chrono::steady_clock::now() + kPlanWait;
    while (std::chrono::steady_clock::now() < deadline) {
      auto plan = plans.wait_for_sample(100ms);
      if (plan && plan->state_seq() == seq) return plan;
    }
    return std::nullopt;
  }
};

// Every safewalk topic, both directions, on one participant.
struct AllEndpoints {
  AllEndpoints(int domain, const client::NodeOptions& options)
      : node(domain, options), state_w(node), crowd_w(node), goal_w(node), plan_r(node), diag_r(node) {}
  client::Node node;
  client::Writer<safewalk::RobotState> state_w;
  client::Writer<safewalk::CrowdObservation> crowd_w;
  client::Writer<safewalk::WalkGoal> goal_w;
  client::Reader<safewalk::WalkPlan> plan_r;
  client::Reader<safewalk::ServerDiagnostics> diag_r;
  int matched() const {
    return state_w.matched() + crowd_w.matched() + goal_w.matched() + plan_r.matched() + diag_r.matched();
  }
};

// Waits the whole window; the largest matched count seen.
template <class F>
int max_matched_over(std::chrono::steady_clock::duration window, F matched) {
  int seen = 0;
  const auto end = std::chrono::steady_clock::now() + window;
  while (std::chrono::steady_clock::now() < end) {
    seen = std::max(seen, matched());
    std::this_thread::sleep_for(50ms);
  }
  return seen;
}

int exit_code(ChildProcess& p, std::chrono::milliseconds timeout) {
  const auto status = p.wait_exit(timeout);
  if (!status) return -1;
  return WIFEXITED(*status) ? WEXITSTATUS(*status) : -2;
}

}  // namespace

// A secure server and a secure simulator (separate processes): every state
// of a short walk is answered.
TEST(dds_security, SecureSimWalksWithSecureServer) {
  const int domain = safewalk::test::private_domain_id();
  auto server = start_server(domain, kRobotA);
  ChildProcess sim(SAFEWALK_SIM_BIN,
                   {"--scenario", std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/goal_5m.yaml", "--domain",
                    std::to_string(domain), "--robot-id", kRobotA, "--security", role("sim-a"), "--duration", "1",
                    "--discovery-timeout", "20"});
  ASSERT_EQ(exit_code(sim, 60000ms), 0) << sim.stderr_text() << "\nserver: " << server->stderr_text();
  EXPECT_NE(sim.stdout_text().find("states sent 10, plans received 10"), std::string::npos) << sim.stdout_text();
}

// A participant without credentials matches no safewalk endpoint, and the
// goals it writes reach no one: the server's plans carry the legitimate
// goal's goal_seq and fate.
TEST(dds_security, UnauthenticatedParticipantIsIgnored) {
  const int domain = safewalk::test::private_domain_id();
  auto server = start_server(domain, kRobotA);
  Robot robot(domain, secure(role("sim-a"), kRobotA));
  client::Writer<safewalk::WalkGoal> goals(robot.node);  // the sim identity may write goals
  ASSERT_TRUE(robot.wait_for_server(kHandshake) && goals.wait_for_match(kHandshake)) << server->stderr_text();

  AllEndpoints intruder(domain, client::NodeOptions{});
  goals.write(safewalk::test::velocity_goal(kRobotA, kLegitGoalSeq, kLegitSpeed));
  ASSERT_TRUE(goals.wait_for_acknowledgments(5s));
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    intruder.goal_w.write(safewalk::test::velocity_goal(kRobotA, kForgedGoalSeq + seq, kForgedSpeed));
    const auto plan = robot.plan_for(kRobotA, seq);
    ASSERT_TRUE(plan.has_value()) << "no plan for state " << seq;
    EXPECT_EQ(plan->goal_seq(), kLegitGoalSeq);
    EXPECT_EQ(plan->goal_fate(), safewalk::GOAL_ACCEPTED) << plan->goal_message();
  }
  EXPECT_EQ(max_matched_over(kRefusalWindow, [&] { return intruder.matched(); }), 0);
  EXPECT_EQ(intruder.plan_r.queued(), 0u);
  EXPECT_EQ(intruder.diag_r.queued(), 0u);
}

// The control of the test above: with the server and robot on plain DDS
// (no --security), the same intruder matches and its goal is the one the
// plans answer.
TEST(dds_security, WithoutSecurityTheIntruderSteers) {
  const int domain = safewalk::test::private_domain_id();
  ChildProcess server(SAFEWALK_SERVER_BIN, {"--domain", std::to_string(domain), "--robot-id", kRobotA,
                                            "--stats-period", "0"});
  Robot robot(domain, client::NodeOptions{});
  ASSERT_TRUE(robot.wait_for_server(kHandshake)) << server.stderr_text();
  AllEndpoints intruder(domain, client::NodeOptions{});
  ASSERT_TRUE(intruder.goal_w.wait_for_match(kHandshake));
  intruder.goal_w.write(safewalk::test::velocity_goal(kRobotA, kForgedGoalSeq, kForgedSpeed));
  ASSERT_TRUE(intruder.goal_w.wait_for_acknowledgments(5s));
  const auto plan = robot.plan_for(kRobotA, 1);
  ASSERT_TRUE(plan.has_value());
  EXPECT_EQ(plan->goal_seq(), kForgedGoalSeq);
  EXPECT_GT(intruder.matched(), 0);
}

// safewalk-bridge --security with a sim identity: a JSON state is answered
// by the secure server.
TEST(dds_security, SecureBridgeGetsPlans) {
  const int domain = safewalk::test::private_domain_id();
  auto server = start_server(domain, kRobotA);
  const std::string state =
      R"({"state": {"seq": 1, "stamp": 0, "com": {"x": 0, "y": 0}, "com_velocity": {"x": 0, "y": 0}, )"
      R"("com_acceleration": {"x": 0, "y": 0}, "support": {"position": {"x": 0, "y": 0.05}, "theta": 0, )"
      R"("side": "SIDE_LEFT", "start_time": 0, "duration": 0.8}, "step_elapsed": 0}})";
  ChildProcess bridge("/bin/sh", {"-c", "echo '" + state + "' | " + SAFEWALK_BRIDGE_BIN + " --domain " +
                                            std::to_string(domain) + " --robot-id " + kRobotA + " --security " +
                                            role("sim-a") + " --discovery-timeout 20 --timeout 20"});
  ASSERT_EQ(exit_code(bridge, 60000ms), 0) << bridge.stderr_text();
  const std::string out = bridge.stdout_text();
  EXPECT_NE(out.find("\"state_seq\":1"), std::string::npos) << out << bridge.stderr_text();
  EXPECT_EQ(out.find("\"error\""), std::string::npos) << out;
}

// The listen identity reads plans (safewalk-listen --security) but may not
// write goals: the writer is refused at creation.
TEST(dds_security, ListenReadsPlansButCannotWriteGoals) {
  const int domain = safewalk::test::private_domain_id();
  auto server = start_server(domain, kRobotA);
  {
    client::Node listen_node(domain, secure(role("listen"), kRobotA));
    EXPECT_THROW(client::Writer<safewalk::WalkGoal> goals(listen_node), client::DdsError);
    EXPECT_THROW(client::Writer<safewalk::RobotState> states(listen_node), client::DdsError);
    client::Reader<safewalk::WalkPlan> plans(listen_node);  // allowed
  }
  Robot robot(domain, secure(role("robot-a"), kRobotA));
  ASSERT_TRUE(robot.wait_for_server(kHandshake)) << server->stderr_text();
  ASSERT_TRUE(robot.plan_for(kRobotA, 1).has_value());
  // Plans are transient local: a listener started now prints the last one.
  ChildProcess listen(SAFEWALK_LISTEN_BIN, {"--domain", std::to_string(domain), "--robot-id", kRobotA, "--security",
                                           role("listen"), "--count", "1", "--timeout", "30"});
  ASSERT_EQ(exit_code(listen, 40000ms), 0) << listen.stderr_text();
  EXPECT_NE(listen.stdout_text().find("\"state_seq\":1"), std::string::npos) << listen.stdout_text();
}

// With two robot ids, robot a's identity can neither write b's states nor
// read b's plans: in b's partition its endpoints are refused at creation, in
// its own partition they never match b's server; b itself is served.
TEST(dds_security, RobotIdentityIsConfinedToItsRobotId) {
  const int domain = safewalk::test::private_domain_id();
  auto server = start_server(domain, kRobotB);
  {
    client::Node a_as_b(domain, secure(role("robot-a"), kRobotB));
    EXPECT_THROW(client::Writer<safewalk::RobotState> states(a_as_b), client::DdsError);
    EXPECT_THROW(client::Reader<safewalk::WalkPlan> plans(a_as_b), client::DdsError);
  }
  {
    client::Node a_as_any(domain, secure(role("robot-a"), ""));  // partition safewalk.*
    EXPECT_THROW(client::Writer<safewalk::RobotState> states(a_as_any), client::DdsError);
    EXPECT_THROW(client::Reader<safewalk::WalkPlan> plans(a_as_any), client::DdsError);
  }
  Robot b(domain, secure(role("robot-b"), kRobotB));
  ASSERT_TRUE(b.wait_for_server(kHandshake)) << server->stderr_text();
  ASSERT_TRUE(b.plan_for(kRobotB, 1).has_value());

  client::Node a(domain, secure(role("robot-a"), kRobotA));
  client::Writer<safewalk::RobotState> a_states(a);
  client::Reader<safewalk::WalkPlan> a_plans(a);
  for (std::uint64_t seq = 100; seq < 105; ++seq) a_states.write(safewalk::test::standing_state(kRobotB, seq));
  EXPECT_EQ(max_matched_over(kRefusalWindow, [&] { return a_states.matched() + a_plans.matched(); }), 0);
  EXPECT_EQ(a_plans.queued(), 0u);
  // b's plans answer b's states only (state_seq 2), none of a's forged ones.
  const auto plan = b.plan_for(kRobotB, 2);
  ASSERT_TRUE(plan.has_value());
  while (auto extra = b.plans.take()) EXPECT_LT(extra->state_seq(), 100u);
}

// An identity signed by another CA (a second security-setup run) is refused.
TEST(dds_security, IdentityOfAnotherCaIsRefused) {
  const int domain = safewalk::test::private_domain_id();
  auto server = start_server(domain, kRobotA);
  Robot legit(domain, secure(role("robot-a"), kRobotA));
  ASSERT_TRUE(legit.wait_for_server(kHandshake)) << server->stderr_text();
  Robot stranger(domain, secure(other_ca_role("sim-a"), kRobotA));
  client::Writer<safewalk::WalkGoal> stranger_goals(stranger.node);
  client::Writer<safewalk::CrowdObservation> stranger_crowds(stranger.node);
  stranger.states.write(safewalk::test::standing_state(kRobotA, 1));
  EXPECT_EQ(max_matched_over(kRefusalWindow,
                             [&] {
                               return stranger.states.matched() + stranger.plans.matched() +
                                      stranger_goals.matched() + stranger_crowds.matched();
                             }),
            0);
  EXPECT_EQ(stranger.plans.queued(), 0u);
}

// A missing security file: one line naming it, exit 1, for every executable.
TEST(dds_security, MissingFileIsOneLineAndExitOne) {
  const std::string missing = "/nonexistent/safewalk-security";
  const std::vector<std::pair<std::string, std::vector<std::string>>> runs = {
      {SAFEWALK_SERVER_BIN, {"--security", missing}},
      {SAFEWALK_LISTEN_BIN, {"--security", missing, "--timeout", "1"}},
      {SAFEWALK_BRIDGE_BIN, {"--security", missing}},
      {SAFEWALK_SIM_BIN,
       {"--scenario", std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/goal_5m.yaml", "--security", missing}},
  };
  for (const auto& [program, args] : runs) {
    ChildProcess p(program, args);
    EXPECT_EQ(exit_code(p, 20000ms), 1) << program;
    const std::string err = p.stderr_text();
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << program << ": " << err;
    EXPECT_NE(err.find(missing + "/identity_ca.pem"), std::string::npos) << program << ": " << err;
  }
}

// A folder whose permissions are not signed by its permissions CA (here the
// other CA's certificate replaces it) does not start: one line, exit 1.
TEST(dds_security, PermissionsOfAnotherCaDoNotStart) {
  const std::string mixed = "/tmp/safewalk-security-mixed-" + std::to_string(getpid());
  const std::string copy = "rm -rf " + mixed + " && cp -r " + role("listen") + " " + mixed + " && cp " +
                           SAFEWALK_SECURITY_OTHER_DIR + "/ca/ca.pem " + mixed + "/permissions_ca.pem";
  ASSERT_EQ(std::system(copy.c_str()), 0);
  ChildProcess listen(SAFEWALK_LISTEN_BIN, {"--domain", std::to_string(safewalk::test::private_domain_id()),
                                           "--security", mixed, "--timeout", "1"});
  EXPECT_EQ(exit_code(listen, 20000ms), 1);
  const std::string err = listen.stderr_text();
  EXPECT_NE(err.find("safewalk-listen: cannot create a participant"), std::string::npos) << err;
  EXPECT_NE(err.find("DDS Security files of '" + mixed + "'"), std::string::npos) << err;
  std::system(("rm -rf " + mixed).c_str());
}

// Rerunning security-setup on an existing folder keeps the CA and every
// role folder (nothing is made again).
TEST(dds_security, SetupRerunKeepsEverything) {
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const std::string dir = SAFEWALK_SECURITY_DIR;
  const std::string ca = read(dir + "/ca/ca.pem");
  const std::string cert = read(dir + "/robot-a/cert.pem");
  ASSERT_FALSE(ca.empty());
  ChildProcess rerun(std::string(SAFEWALK_SOURCE_DIR) + "/scripts/security-setup",
                     {dir, "--robot-id", kRobotA, "--robot-id", kRobotB});
  ASSERT_EQ(exit_code(rerun, 60000ms), 0) << rerun.stderr_text();
  EXPECT_EQ(read(dir + "/ca/ca.pem"), ca);
  EXPECT_EQ(read(dir + "/robot-a/cert.pem"), cert);
  EXPECT_NE(rerun.stdout_text().find("keeping the CA"), std::string::npos) << rerun.stdout_text();
  EXPECT_EQ(rerun.stdout_text().find("security-setup: made"), std::string::npos) << rerun.stdout_text();
}
