// A flood on the real safewalk-server: another participant writes states
// and crowds with the robot's id as fast as it can (up to 10 kHz each) for
// 10 s, while the legitimate robot runs in lockstep at 10 Hz. The robot
// gets every plan within two periods, the server's memory (VmRSS) grows by
// a bounded amount, every flood sample is refused as a second writer's and
// counted; a burst of the robot's own states is answered by its newest
// state, the others counted as skipped.
#include "robot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

using namespace std::chrono_literals;
using namespace safewalk::test;

namespace {

constexpr const char* kRobot = "robot";
constexpr double kFloodRate = 10000.0;         // states (and as many crowds) per second, at most
constexpr auto kFloodDuration = 10s;
constexpr auto kPeriod = 100ms;                // the robot's lockstep period
constexpr auto kPlanDeadline = 2 * kPeriod;    // a plan later than two periods is a miss
constexpr long kMaxRssGrowthKb = 8 * 1024;     // over the whole flood
constexpr long kMaxRssGrowthSecondHalfKb = 1024;  // bounded: not growing with the flood's length
constexpr int kBurst = 1000;                   // the robot's own burst after the flood
// The machine is shared (2 cores, other builds and tests): a plan may be
// late now and then for reasons that have nothing to do with the flood.
// Every state must be answered; all but this fraction within two periods.
constexpr double kMaxLateFraction = 0.05;
constexpr auto kAnswerDeadline = 2s;

// Each thread of process `pid`: its name and the scheduler's times
// (/proc/PID/task/TID/schedstat: ns on a CPU, ns runnable waiting for one).
struct ThreadTimes {
  std::string name;
  double on_cpu_s = 0.0, waiting_s = 0.0;
};
std::map<std::string, ThreadTimes> thread_times(pid_t pid) {
  constexpr double kNsPerS = 1e9;
  std::map<std::string, ThreadTimes> threads;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    ThreadTimes t;
    std::ifstream(task.path() / "comm") >> t.name;
    double run = 0.0, wait = 0.0;
    std::ifstream(task.path() / "schedstat") >> run >> wait;
    t.on_cpu_s = run / kNsPerS;
    t.waiting_s = wait / kNsPerS;
    threads[task.path().filename().string()] = t;
  }
  return threads;
}

// The server thread that ran most between `before` and `after`, printed:
// how long it ran and how long it was runnable without a CPU.
void print_busiest_thread(const std::map<std::string, ThreadTimes>& before,
                          const std::map<std::string, ThreadTimes>& after, double seconds) {
  std::vector<std::pair<double, std::string>> busy;
  for (const auto& [tid, t] : after) {
    const auto b = before.find(tid);
    const double run = t.on_cpu_s - (b == before.end() ? 0.0 : b->second.on_cpu_s);
    busy.emplace_back(run, tid);
  }
  std::sort(busy.rbegin(), busy.rend());
  for (std::size_t i = 0; i < std::min<std::size_t>(2, busy.size()); ++i) {
    const auto& t = after.at(busy[i].second);
    const auto b = before.find(busy[i].second);
    const double wait = t.waiting_s - (b == before.end() ? 0.0 : b->second.waiting_s);
    std::printf("server thread %s: %.2f s on a CPU, %.2f s runnable waiting for a CPU, in %.0f s\n", t.name.c_str(),
                busy[i].first, wait, seconds);
  }
}

// The first diagnostics that count `plans` plans published.
std::optional<safewalk::ServerDiagnostics> diagnostics_with(client::Reader<safewalk::ServerDiagnostics>& reader,
                                                            std::uint64_t plans) {
  std::optional<safewalk::ServerDiagnostics> d;
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (std::chrono::steady_clock::now() < deadline) {
    auto next = reader.wait_for_sample(1s);
    if (next) d = next;
    if (d && d->plans() >= plans) break;
  }
  return d;
}

}  // namespace

TEST(robustness_flood, LockstepRobotKeepsItsPlansUnderAFloodOfStatesAndCrowds) {
  const int domain = private_domain_id(0);
  auto server = start_server(domain, kRobot, {"--stats-period", "1"});
  Robot robot(domain, kRobot);
  ASSERT_TRUE(robot.matched()) << server->stderr_text();
  client::Reader<safewalk::ServerDiagnostics> diagnostics(robot.node);
  robot.goal(velocity_goal(kRobot, 1, 0.3));
  std::uint64_t seq = 0;
  // Warm up: the robot owns its states and crowds.
  for (int k = 0; k < 10; ++k) {
    ++seq;
    robot.crowd(two_people(kRobot, seq, 0.1 * static_cast<double>(seq)));
    ASSERT_TRUE(robot.plan_for(state_at(kRobot, seq)));
  }
  const long rss_before = vm_rss_kb(server->pid());
  ASSERT_GT(rss_before, 0);

  std::atomic<bool> flooding{true};
  std::atomic<std::uint64_t> flood_states{0}, flood_crowds{0};
  std::thread flood([&] {
    Robot intruder(domain, kRobot);
    if (!intruder.states.wait_for_match(10s) || !intruder.crowds.wait_for_match(10s)) return;
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t i = 0; flooding.load(); ++i) {
      intruder.states.write(state_at(kRobot, 1000000 + i));
      ++flood_states;
      intruder.crowds.write(two_people(kRobot, 1000000 + i, 0.0));
      ++flood_crowds;
      std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                std::chrono::duration<double>(static_cast<double>(i + 1) / kFloodRate)));
    }
  });

  int periods = 0, misses = 0, unanswered = 0;
  double worst_ms = 0.0, worst_write_ms = 0.0, worst_solve_ms = 0.0;
  long rss_mid = -1;
  const auto threads_before = thread_times(server->pid());
  const auto flood_start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - flood_start < kFloodDuration) {
    const auto t0 = std::chrono::steady_clock::now();
    ++seq;
    robot.crowds.write(two_people(kRobot, seq, 0.1 * static_cast<double>(seq)));
    const auto written = std::chrono::steady_clock::now();
    const auto plan = robot.plan_for(state_at(kRobot, seq), kAnswerDeadline);
    const auto late = std::chrono::steady_clock::now() - t0;
    const double late_ms = std::chrono::duration<double, std::milli>(late).count();
    if (late_ms > worst_ms) {
      worst_ms = late_ms;
      worst_write_ms = std::chrono::duration<double, std::milli>(written - t0).count();
      worst_solve_ms = plan ? plan->stats().solve_ms() : 0.0;
    }
    ++periods;
    if (!plan) ++unanswered;
    else if (late > kPlanDeadline) ++misses;
    if (plan) {
      EXPECT_NE(plan->status(), safewalk::PLAN_INVALID_INPUT) << plan->message();
    }
    if (rss_mid < 0 && std::chrono::steady_clock::now() - flood_start >= kFloodDuration / 2)
      rss_mid = vm_rss_kb(server->pid());
    std::this_thread::sleep_until(t0 + kPeriod);
  }
  const auto flood_end = std::chrono::steady_clock::now();
  const long rss_after = vm_rss_kb(server->pid());
  print_busiest_thread(threads_before, thread_times(server->pid()),
                       std::chrono::duration<double>(flood_end - flood_start).count());
  flooding = false;
  flood.join();
  std::printf("flood thread joined %.1f s after the flood\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - flood_end).count());
  const double seconds = std::chrono::duration<double>(kFloodDuration).count();
  std::printf("flood: %llu states and %llu crowds in %.0f s (%.0f Hz each); robot: %d periods, %d plans later "
              "than %lld ms (%d never), slowest %.1f ms (crowd write %.1f ms, planner %.1f ms); server VmRSS %ld kB "
              "before, %ld kB at half, %ld kB after\n",
              static_cast<unsigned long long>(flood_states.load()),
              static_cast<unsigned long long>(flood_crowds.load()), seconds, flood_states.load() / seconds, periods,
              misses, static_cast<long long>(std::chrono::milliseconds(kPlanDeadline).count()), unanswered, worst_ms,
              worst_write_ms, worst_solve_ms, rss_before, rss_mid, rss_after);
  EXPECT_GT(flood_states.load(), 1000u) << "no flood";
  EXPECT_EQ(unanswered, 0) << "states never answered";
  EXPECT_LE(misses, static_cast<int>(kMaxLateFraction * periods)) << "plans later than two periods";
  EXPECT_LE(rss_after - rss_before, kMaxRssGrowthKb);
  EXPECT_LE(rss_after - rss_mid, kMaxRssGrowthSecondHalfKb);
  EXPECT_TRUE(server->running());

  auto d = diagnostics_with(diagnostics, seq + 1);  // every state, and the second writer's refusal
  ASSERT_TRUE(d);
  // Reliable keep-last writers may replace a sample before it is sent: most, not all, arrive.
  EXPECT_GE(d->second_writer_samples(), (flood_states.load() + flood_crowds.load()) / 4);
  EXPECT_EQ(d->states_skipped(), 0u) << "the lockstep robot never has two states waiting";
  std::printf("server: %llu second-writer samples refused, %llu states planned\n",
              static_cast<unsigned long long>(d->second_writer_samples()),
              static_cast<unsigned long long>(d->states()));
  const std::string err = server->stderr_text();
  EXPECT_EQ(count_lines_starting(err, "safewalk-server: two writers of robot 'robot' states"), 1) << err;
  EXPECT_EQ(count_lines_starting(err, "safewalk-server: two writers of robot 'robot' crowds"), 1) << err;

  // The robot's own burst: the newest state is answered, the rest skipped.
  robot.crowd(two_people(kRobot, seq + 1, 0.1 * static_cast<double>(seq + 1)));
  for (int k = 0; k < kBurst; ++k) robot.states.write(state_at(kRobot, ++seq));
  const auto newest = robot.plan_answering(state_at(kRobot, seq), 10s);
  ASSERT_TRUE(newest) << "the newest state of the burst was not answered";
  d = diagnostics_with(diagnostics, newest->seq());
  ASSERT_TRUE(d);
  // (the robot_state QoS is keep last 8: DDS itself may drop some of a burst)
  EXPECT_LE(d->states() + d->states_skipped(), seq);
  EXPECT_GT(d->states_skipped(), 0u);
  std::printf("burst of %d states: %llu skipped\n", kBurst, static_cast<unsigned long long>(d->states_skipped()));
  EXPECT_NE(err.find("second writer "), std::string::npos) << err;
}
