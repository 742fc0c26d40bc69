// safewalk-server and safewalk-sim as separate processes on a private DDS
// domain: the run completes, every state gets its plan, the log passes the
// checker; the corridor (safewalk-server --map corridor) is walked to its goal
// clear of every obstacle voxel (brute force over the octree, map_oracle.hpp);
// and the sim's error paths exit non-zero with one clear line (no planner, a
// bad scenario, a missing map, a server without the scenario's map).
#include "checker_util.hpp"
#include "map_oracle.hpp"
#include "private_domain.hpp"
#include "safewalk/planner/types.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <spawn.h>
#include <sys/wait.h>
#include <chrono>
#include <thread>

extern char** environ;

using namespace safewalk::sim::testing;
using nlohmann::json;
using Vec2 = Eigen::Vector2d;

namespace {

// The index-th DDS domain held by this process alone (private_domain.hpp).
int private_domain(int index) { return safewalk::test::private_domain_id(index); }

class Server {
 public:
  explicit Server(int domain, const std::vector<std::string>& extra = {}) {
    const std::string d = std::to_string(domain);
    std::vector<std::string> args = {SAFEWALK_SERVER_EXE, "--domain", d};
    args.insert(args.end(), extra.begin(), extra.end());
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

std::string scenario_file(const std::string& name) {
  return std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
}

int count_lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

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

TEST(DdsLoop, CrowdScenarioThroughServerAndSimulator) {
  // The 16-person crowd (config/scenarios/crowd.yaml) over DDS: every
  // state answered, people logged, the log passes the independent checker, and
  // the run matches the in-process driver's (the same planner library).
  const int domain = private_domain(9);
  Server server(domain, {"--strategy", "mitigation"});
  ASSERT_TRUE(server.started());
  const auto log = scratch_dir("dds") / "crowd.jsonl";
  const auto r = run_command(sim("--scenario " + scenario_file("crowd") + " --domain " + std::to_string(domain) +
                                 " --log " + log.string()));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(server.stop(), 0);
  const auto lines = read_lines(log);
  ASSERT_GT(lines.size(), 3u);
  const json& summary = lines.back();
  ASSERT_EQ(summary["type"], "summary");
  EXPECT_EQ(summary["states_sent"], summary["plans_received"]);
  EXPECT_GE(summary["states_sent"].get<int>(), 50);
  // The whole SolveStats crosses the wire (a crowd period solves at least once).
  EXPECT_GE(summary["solves_max"].get<int>(), 1);
  EXPECT_GE(summary["iterations_max"].get<int>(), 1);
  bool saw_people = false, saw_prediction = false;
  for (const auto& l : lines) {
    if (l["type"] != "step") continue;
    saw_people |= !l["people"].empty();
    saw_prediction |= l.contains("collision_delay") && l["collision_delay"].is_number() && l["collision_delay"] >= 0;
  }
  EXPECT_TRUE(saw_people);
  EXPECT_TRUE(saw_prediction) << "the crowd walks against the robot: some plan must predict a collision";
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

TEST(DdsLoop, CorridorOverDdsReachesItsGoalClearOfEveryObstacleVoxel) {
  // The server plans with the scenario's map, found the way scripts/demo does.
  const auto printed = run_command(sim("--scenario " + scenario_file("corridor") + " --print-map"));
  ASSERT_EQ(printed.status, 0) << printed.output;
  const std::string map_file = printed.output.substr(0, printed.output.find('\n'));
  ASSERT_TRUE(std::filesystem::exists(map_file)) << printed.output;
  const int domain = private_domain(4);
  Server server(domain, {"--map", "corridor"});
  ASSERT_TRUE(server.started());
  const auto log = scratch_dir("dds-corridor") / "corridor.jsonl";
  const auto r = run_command(sim("--scenario " + scenario_file("corridor") + " --log-plan-samples -1 --domain " +
                                 std::to_string(domain) + " --log " + log.string()));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("scenario corridor: completed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("goal reached at"), std::string::npos) << r.output;
  EXPECT_EQ(server.stop(), 0);

  const auto lines = read_lines(log);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front()["map"], map_file);
  const double R = lines.front()["obstacle_radius"].get<double>();
  EXPECT_EQ(R, 0.5);
  const json& summary = lines.back();
  EXPECT_EQ(summary["outcome"], "completed");
  EXPECT_EQ(summary["plans_received"], summary["states_sent"]);
  EXPECT_FALSE(summary["goal_reached_time"].is_null());
  EXPECT_TRUE(std::filesystem::exists(log.string() + ".map.json"));
  const CheckResult check = check_runlog(log.string());
  EXPECT_EQ(check.status, 0) << check.output;
  EXPECT_NE(check.output.find("obstacles checked"), std::string::npos) << check.output;

  const MapOracle oracle(map_file);
  double com_min = 1e9, plan_min = 1e9;
  int states = 0, samples = 0, with_obstacle_in_plan = 0;
  for (const auto& l : lines) {
    if (l["type"] != "step") continue;
    ++states;
    com_min = std::min(com_min, oracle.distance(Vec2(l["com"][0].get<double>(), l["com"][1].get<double>())) - R);
    if (!l.contains("plan")) continue;
    EXPECT_EQ(l["plan"].size() + 1, l["plan_samples"].get<std::size_t>());  // all samples but the state
    if (l["obstacle_clearance"].get<double>() < 0.5 * safewalk::planner::kNoObstacleClearance) ++with_obstacle_in_plan;  // the server has the map
    for (const auto& p : l["plan"]) {
      ++samples;
      plan_min = std::min(plan_min, oracle.distance(Vec2(p["com"][0].get<double>(), p["com"][1].get<double>())) - R);
    }
  }
  EXPECT_GT(states, 300);
  EXPECT_GT(samples, 300 * 10);
  EXPECT_EQ(with_obstacle_in_plan, states - 1);  // every plan sees the corridor's walls
  EXPECT_GE(com_min, -1e-6);
  EXPECT_GE(plan_min, -1e-6);
  RecordProperty("min_com_clearance", std::to_string(com_min));
  RecordProperty("min_plan_clearance", std::to_string(plan_min));
}

TEST(DdsLoop, ServerWithoutTheScenariosMapIsAClearError) {
  const int domain = private_domain(5);
  Server server(domain);  // no --map
  ASSERT_TRUE(server.started());
  const auto log = scratch_dir("dds-nomap") / "corridor.jsonl";
  const auto r = run_command(sim("--scenario " + scenario_file("corridor") + " --domain " + std::to_string(domain) +
                                 " --log " + log.string()));
  EXPECT_EQ(server.stop(), 0);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("safewalk-sim: the plan for state 0 reports no obstacle in range"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("start safewalk-server with --map"), std::string::npos) << r.output;
  const auto lines = read_lines(log);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back()["failure"], "planner_without_map");
  const CheckResult check = check_runlog(log.string());
  EXPECT_EQ(check.status, 0) << check.output;
}

TEST(DdsLoop, MissingMapIsAClearError) {
  const auto dir = scratch_dir("dds-missing-map");
  std::ofstream(dir / "lost.yaml") << "name: lost\nmap: no_such_map\n";
  // Before any DDS entity: no server needed, nothing else printed.
  const auto r = run_command(sim("--scenario " + (dir / "lost.yaml").string() + " --discovery-timeout 1 --domain " +
                                 std::to_string(private_domain(6))));
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(count_lines(r.output), 1) << r.output;
  EXPECT_EQ(r.output.find("safewalk-sim: " + (dir / "lost.yaml").string() +
                          ": key 'map': map 'no_such_map': file not found (looked in: "),
            0u)
      << r.output;
  const auto printed = run_command(sim("--scenario " + (dir / "lost.yaml").string() + " --print-map"));
  EXPECT_NE(printed.status, 0);
  EXPECT_EQ(count_lines(printed.output), 1) << printed.output;
  // A corrupt map file next to the scenario: same, with load_map's reason.
  std::ofstream(dir / "broken.bt") << "not an octomap\n";
  std::ofstream(dir / "broken.yaml") << "name: broken\nmap: broken.bt\n";
  const auto b = run_command(sim("--scenario " + (dir / "broken.yaml").string() + " --domain " +
                                 std::to_string(private_domain(6))));
  EXPECT_NE(b.status, 0);
  EXPECT_EQ(count_lines(b.output), 1) << b.output;
  EXPECT_NE(b.output.find("key 'map': map '" + (dir / "broken.bt").string() + "': "), std::string::npos) << b.output;
}
