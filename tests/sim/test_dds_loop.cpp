// safewalk-server and safewalk-sim as separate processes on a private DDS
// domain: the run completes, every state gets its plan, the log passes the
// checker; and the sim's error paths exit non-zero with one clear line.
#include "checker_util.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <spawn.h>
#include <sys/wait.h>
#include <chrono>
#include <thread>

extern char** environ;

using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

// A domain of this process (parallel ctest runs do not hear each other).
int private_domain(int offset) { return 1 + (static_cast<int>(getpid()) * 3 + offset) % 230; }

class Server {
 public:
  explicit Server(int domain) {
    const std::string d = std::to_string(domain);
    std::vector<std::string> args = {SAFEWALK_SERVER_EXE, "--domain", d};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Server() { stop(); }
  int stop() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  bool started() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

std::string sim(const std::string& args) { return std::string(SAFEWALK_SIM_EXE) + " " + args; }

}  // namespace

TEST(DdsLoop, SimulatorAndServerWalkTheDemoInLockstep) {
  const int domain = private_domain(0);
  Server server(domain);
  ASSERT_TRUE(server.started());
  const auto log = scratch_dir("dds") / "demo.jsonl";
  const auto r = run_command(sim("--scenario " + std::string(SAFEWALK_SOURCE_DIR) +
                                 "/config/scenarios/demo.yaml --duration 4 --domain " +
                                 std::to_string(domain) + " --log " + log.string()));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("scenario demo: completed"), std::string::npos) << r.output;
  EXPECT_EQ(server.stop(), 0);
  const auto lines = read_lines(log);
  ASSERT_FALSE(lines.empty());
  const json& summary = lines.back();
  EXPECT_EQ(summary["type"], "summary");
  EXPECT_EQ(summary["states_sent"], 40);
  EXPECT_EQ(summary["plans_received"], 40);
  EXPECT_EQ(lines.front()["driver"], "dds_lockstep");
  const CheckResult check = check_runlog(log.string());
  EXPECT_EQ(check.status, 0) << check.output;
}

TEST(DdsLoop, RealtimeRunFollowsThePlansAtTenHertz) {
  const int domain = private_domain(3);
  Server server(domain);
  ASSERT_TRUE(server.started());
  const auto log = scratch_dir("dds-rt") / "crowd.jsonl";
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_command(sim("--scenario " + std::string(SAFEWALK_SOURCE_DIR) +
                                 "/config/scenarios/crowd.yaml --duration 2 --realtime --domain " +
                                 std::to_string(domain) + " --log " + log.string()));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(server.stop(), 0);
  EXPECT_GE(wall, 1.9);  // 20 periods of 0.1 s of wall clock
  const auto lines = read_lines(log);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front()["driver"], "dds_realtime");
  const json& summary = lines.back();
  EXPECT_EQ(summary["states_sent"], 20);
  EXPECT_EQ(summary["plans_received"].get<int>() + summary["plans_stale"].get<int>(), 20);
  const CheckResult check = check_runlog(log.string());
  EXPECT_EQ(check.status, 0) << check.output;
}

TEST(DdsLoop, NoPlannerIsAClearError) {
  const auto r = run_command(sim("--scenario " + std::string(SAFEWALK_SOURCE_DIR) +
                                 "/config/scenarios/demo.yaml --discovery-timeout 1 --domain " +
                                 std::to_string(private_domain(1))));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("safewalk-sim: no planner found on domain"), std::string::npos) << r.output;
}

TEST(DdsLoop, BadScenarioIsAClearError) {
  const auto dir = scratch_dir("dds-bad");
  std::ofstream(dir / "bad.yaml") << "goal: {mode: run}\n";
  const auto r = run_command(sim("--scenario " + (dir / "bad.yaml").string() + " --domain " +
                                 std::to_string(private_domain(2))));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("goal.mode"), std::string::npos) << r.output;
}
