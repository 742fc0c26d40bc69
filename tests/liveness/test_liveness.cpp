// Liveness of the simulated robot (safewalk-sim --realtime) when the planning
// service dies: real safewalk-server and safewalk-sim processes on private
// DDS domains, the server killed with SIGKILL mid-walk.
//   - killed at 20 seeded random times across the shipped scenarios, the
//     robot follows the last plan's stopping continuation to rest: at the
//     end |CoM velocity| < goal.stop_speed, no failure (no fall), a
//     planner_lost event, and the run log passes the independent checker; a
//     person walking into the robot at rest is reported apart, not as a
//     failure, and a collision with the robot still moving is one
//     (kAtRestAtCollision below);
//   - restarted 0.5 s and 3 s after the kill, the sim follows the new
//     server's plans within 1 s of its first plan, to the end of the run;
//   - no DDS call of the realtime loop blocks: the periods that started more
//     than tau late are counted by the sim (summary "period_overruns",
//     "max_period_lateness_ms"); a few are allowed on a loaded machine, a
//     stall of a second (a dead reader's acknowledgment awaited) is not.
#include "checker_util.hpp"
#include "private_domain.hpp"
#include "safewalk/planner/config.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <random>
#include <thread>

extern char** environ;

using namespace safewalk::sim::testing;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kTau = 0.1;                 // s, the shipped configuration's period
constexpr double kRunAfterKill = 3.5;        // s of simulated walk after the kill: the stop takes N tau = 1.8 s
constexpr double kMaxLatenessMs = 500.0;     // a period may start late on a loaded machine, never by a 1 s stall
constexpr int kAllowedOverrunsPerRun = 5;    // periods that started more than tau late, per run
constexpr double kResumeWithin = 1.0;        // s from the restarted server's first plan to its plan being followed
constexpr int kParallelRuns = 3;             // server + sim pairs at once (each on its own domain)
constexpr double kStartTimeout = 15.0;       // s for the sim to find the planner and log its first step
constexpr auto kPoll = std::chrono::milliseconds(10);
// Passive safety (thesis chapter 4): a robot that cannot avoid a collision
// is at rest when it happens. The people of the scenarios walk at constant
// velocity, as the planner predicts them, and the stopping continuation
// among people keeps clear of those predictions until the robot is at rest
// (docs/planner.md, "The stopping continuation"); the plans' own stops end
// with |CoM velocity| <= 1e-3 m/s, which the plant, following their jerks,
// reproduces. So a collision counts as a person walking into a robot at
// rest only when the robot's speed (|CoM velocity|, every direction: a robot
// sliding sideways into a person is not at rest) is below the planner's own
// "at rest", goal.stop_speed (0.05 m/s, config/server.yaml): a robot still
// stopping at a collision fails the test.

// A child process (stdout and stderr to `output`, or inherited).
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& output = "") {
    std::vector<std::string> a = args;
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (!output.empty()) {
      posix_spawn_file_actions_addopen(&actions, 1, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&actions, 1, 2);
    }
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0) signal_and_wait(SIGKILL);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  bool started() const { return pid_ > 0; }
  /// Sends `sig` and reaps the process; its exit status, -1 when killed by a signal.
  int signal_and_wait(int sig) {
    if (pid_ <= 0) return -1;
    kill(pid_, sig);
    return wait();
  }
  int wait() {
    if (pid_ <= 0) return -1;
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
};

std::string scenario_file(const std::string& name) {
  return std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
}

std::vector<std::string> server_args(int domain, const std::string& scenario) {
  std::vector<std::string> args = {SAFEWALK_SERVER_EXE, "--domain", std::to_string(domain)};
  const auto map = run_command(std::string(SAFEWALK_SIM_EXE) + " --scenario " + scenario_file(scenario) +
                               " --print-map");
  std::string path = map.output;
  while (!path.empty() && (path.back() == '\n' || path.back() == '\r')) path.pop_back();
  if (!path.empty()) {
    args.push_back("--map");
    args.push_back(path);
  }
  return args;
}

// One realtime run whose server is killed `kill_at` s after the sim logs its
// first steps and, with restart_after >= 0, started again that long after.
struct KillRun {
  std::string scenario;
  double kill_at = 0.0;
  double restart_after = -1.0;
  double duration = 0.0;
  std::filesystem::path log;
  std::filesystem::path output;
  int sim_status = -1;
};

void execute(KillRun& run, int domain) {
  const auto args = server_args(domain, run.scenario);
  auto server = std::make_unique<Child>(args);
  ASSERT_TRUE(server->started());
  const auto start = Clock::now();
  Child sim({SAFEWALK_SIM_EXE, "--scenario", scenario_file(run.scenario), "--realtime", "--domain",
             std::to_string(domain), "--duration", std::to_string(run.duration), "--log", run.log.string()},
            run.output.string());
  ASSERT_TRUE(sim.started());
  // The walk has started when the first step is in the log (the sim found
  // the planner and got its first plan): the kill time counts from there.
  const auto give_up = start + std::chrono::duration<double>(kStartTimeout);
  std::error_code ec;
  while (Clock::now() < give_up && !(std::filesystem::exists(run.log, ec) && std::filesystem::file_size(run.log, ec) > 0))
    std::this_thread::sleep_for(kPoll);
  const auto walking = Clock::now();
  std::this_thread::sleep_until(walking + std::chrono::duration<double>(run.kill_at));
  server->signal_and_wait(SIGKILL);
  if (run.restart_after >= 0.0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(run.restart_after));
    server = std::make_unique<Child>(args);
  }
  run.sim_status = sim.wait();
  server->signal_and_wait(SIGTERM);
}

// Runs every run, kParallelRuns at a time, each pair on a private domain.
void execute_all(std::vector<KillRun>& runs) {
  for (std::size_t first = 0; first < runs.size(); first += kParallelRuns) {
    std::vector<std::thread> threads;
    for (std::size_t i = first; i < std::min(runs.size(), first + kParallelRuns); ++i) {
      const int domain = safewalk::test::private_domain_id(static_cast<int>(i - first));
      threads.emplace_back([&runs, i, domain] { execute(runs[i], domain); });
    }
    for (auto& t : threads) t.join();
  }
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// |v| of a logged vector ([x, y] or {"x", "y"}).
double norm(const json& v) {
  if (v.is_array()) return std::hypot(v[0].get<double>(), v[1].get<double>());
  return std::hypot(v["x"].get<double>(), v["y"].get<double>());
}

// |CoM velocity| of the last step logged at or before time t.
double speed_at(const std::vector<json>& lines, double t) {
  constexpr double kSameTime = 1e-6;  // s: log times are multiples of tau
  double speed = -1.0;
  for (const auto& l : lines) {
    if (l["type"] != "step" || l["t"].get<double>() > t + kSameTime) continue;
    speed = norm(l["com_vel"]);
  }
  return speed;
}

struct Events {
  std::vector<json> lost, back, failures, collisions;
};
Events events_of(const std::vector<json>& lines) {
  Events e;
  for (const auto& l : lines) {
    if (l["type"] != "event") continue;
    if (l["kind"] == "planner_lost") e.lost.push_back(l);
    if (l["kind"] == "planner_back") e.back.push_back(l);
    if (l["kind"] == "failure") e.failures.push_back(l);
    if (l["kind"] == "collision") e.collisions.push_back(l);
  }
  return e;
}

// The realtime loop's overruns, from the summary.
void expect_no_stall(const KillRun& run, const json& summary) {
  EXPECT_LT(summary["max_period_lateness_ms"].get<double>(), kMaxLatenessMs) << run.scenario;
  EXPECT_LE(summary["period_overruns"].get<int>(), kAllowedOverrunsPerRun) << run.scenario;
}

double stop_speed() {
  return safewalk::planner::load_config(std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml").goal.stop_speed;
}

}  // namespace

TEST(Liveness, KilledServerLeavesTheRobotAtRest) {
  const std::vector<std::string> scenarios = {"crossing", "crowd",    "demo",   "walk_05",
                                              "goal_5m",  "corridor", "doorway_crowd"};
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> kill_time(1.0, 6.0);
  const auto dir = scratch_dir("liveness-kill");
  std::vector<KillRun> runs;
  for (int i = 0; i < 20; ++i) {
    KillRun r;
    r.scenario = scenarios[static_cast<std::size_t>(i) % scenarios.size()];
    r.kill_at = kill_time(rng);
    r.duration = r.kill_at + kRunAfterKill;
    r.log = dir / (std::to_string(i) + "-" + r.scenario + ".jsonl");
    r.output = dir / (std::to_string(i) + "-" + r.scenario + ".out");
    runs.push_back(r);
  }
  execute_all(runs);
  const double v_rest = stop_speed();
  int at_rest = 0, hit_at_rest = 0;
  for (const KillRun& run : runs) {
    SCOPED_TRACE(run.scenario + " killed at " + std::to_string(run.kill_at) + " s: " + run.log.string());
    ASSERT_EQ(run.sim_status, 0) << read_text(run.output);
    const auto lines = read_lines(run.log);
    ASSERT_FALSE(lines.empty());
    const json& summary = lines.back();
    ASSERT_EQ(summary["type"], "summary");
    const Events e = events_of(lines);
    EXPECT_TRUE(e.failures.empty()) << e.failures.front().dump();
    EXPECT_EQ(e.lost.size(), 1u) << "the planner is lost once, and never comes back";
    expect_no_stall(run, summary);
    if (!e.collisions.empty()) {
      // Reported apart: a person walking into the robot at rest where its
      // last plan leads it (kAtRestAtCollision).
      const json& c = e.collisions.front();
      const double speed = speed_at(lines, c["t"].get<double>());
      std::printf("[ liveness ] %s killed at %.2f s: person %d walked into the robot at t = %.1f s "
                  "(robot |v| %.3f m/s, towards the person %.3f m/s; person %.3f m/s)\n",
                  run.scenario.c_str(), run.kill_at, c["person_id"].get<int>(), c["t"].get<double>(), speed,
                  c["robot_velocity"].get<double>(), c["person_velocity"].get<double>());
      EXPECT_GE(speed, 0.0) << "no step logged before the collision";
      EXPECT_LT(speed, v_rest) << "the robot was still moving at a collision: " << c.dump();
      ++hit_at_rest;
      continue;
    }
    EXPECT_LT(norm(summary["final_com_vel"]), v_rest) << "the robot is not at rest at the end";
    EXPECT_TRUE(summary["capture_point_in_support"].get<bool>());
    const CheckResult check = check_runlog(run.log.string());
    EXPECT_EQ(check.status, 0) << check.output;
    ++at_rest;
  }
  std::printf("[ liveness ] %d of %zu runs at rest at the end, %d walked into at rest by a person\n", at_rest,
              runs.size(), hit_at_rest);
}

TEST(Liveness, RestartedServerIsFollowedWithinOneSecond) {
  const auto dir = scratch_dir("liveness-restart");
  std::vector<KillRun> runs;
  for (double after : {0.5, 3.0}) {
    KillRun r;
    r.scenario = "walk_05";
    r.kill_at = 3.0;
    r.restart_after = after;
    r.duration = r.kill_at + after + 4.0;
    r.log = dir / ("restart-" + std::to_string(after) + ".jsonl");
    r.output = dir / ("restart-" + std::to_string(after) + ".out");
    runs.push_back(r);
  }
  execute_all(runs);
  for (const KillRun& run : runs) {
    SCOPED_TRACE("restart " + std::to_string(run.restart_after) + " s after the kill: " + run.log.string());
    ASSERT_EQ(run.sim_status, 0) << read_text(run.output);
    const auto lines = read_lines(run.log);
    ASSERT_FALSE(lines.empty());
    const json& summary = lines.back();
    const Events e = events_of(lines);
    EXPECT_TRUE(e.failures.empty()) << e.failures.front().dump();
    ASSERT_EQ(e.lost.size(), 1u);
    ASSERT_EQ(e.back.size(), 1u) << "the restarted server's plans are never followed";
    expect_no_stall(run, summary);
    // The old server's last plan, the new server's first plan (it answers
    // state k0, sent at k0 tau), and the first period that followed a plan
    // of the new server fresh.
    std::uint64_t old_last = 0, new_first = 0;
    double resumed = -1.0, lost_at = e.lost.front()["t"].get<double>();
    int fresh_after = 0, steps_after = 0;
    for (const auto& l : lines) {
      if (l["type"] != "step" || !l.contains("plan_state_seq") || l["plan_state_seq"].is_null()) continue;
      const auto seq = l["plan_state_seq"].get<std::uint64_t>();
      const double t = l["t"].get<double>();
      if (t < lost_at) {
        old_last = std::max(old_last, seq);
        continue;
      }
      if (seq > old_last && new_first == 0) new_first = seq;
      if (new_first != 0) {
        ++steps_after;
        if (l["reply"] == "fresh") {
          ++fresh_after;
          if (resumed < 0.0) resumed = t;
        }
      }
    }
    ASSERT_GT(new_first, 0u);
    ASSERT_GE(resumed, 0.0);
    EXPECT_LE(resumed - static_cast<double>(new_first) * kTau, kResumeWithin);
    EXPECT_GE(fresh_after, steps_after - kAllowedOverrunsPerRun) << "the new server's plans are followed to the end";
    EXPECT_GE(e.back.front()["t"].get<double>(), lost_at);
    const CheckResult check = check_runlog(run.log.string());
    EXPECT_EQ(check.status, 0) << check.output;
  }
}
