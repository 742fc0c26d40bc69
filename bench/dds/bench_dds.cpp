// safewalk-bench-dds — what DDS costs on loopback, per control period.
//
// Starts the real safewalk-server as a separate process on a private domain,
// publishes a velocity goal, then, in lockstep, a RobotState and waits for
// the WalkPlan answering it. Per period:
//   overhead = (plan received - state published) - plan.stats.solve_ms
// i.e. serialization, transport both ways, the server's queue, conversions
// and deserialization. Reported as benchmark counters (median, p99, max) and
// as a final line `dds overhead: median <x> ms, p99 <y> ms` (target: median
// <= 1 ms).
//
//   safewalk-bench-dds [--benchmark_min_time=...] [google benchmark flags]
#include "safewalk/client/node.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <csignal>
#include <fcntl.h>
#include <spawn.h>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

using namespace std::chrono_literals;
namespace client = safewalk::client;

namespace {

constexpr const char* kRobot = "bench";

// The server process and the client endpoints, for the whole program.
class Harness {
 public:
  Harness() : domain_(10 + static_cast<int>(getpid() % 220)) {
    std::vector<std::string> args{SAFEWALK_SERVER_BIN, "--domain", std::to_string(domain_), "--robot-id", kRobot};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&server_, SAFEWALK_SERVER_BIN, nullptr, nullptr, argv.data(), environ) != 0) {
      throw std::runtime_error(std::string("cannot start ") + SAFEWALK_SERVER_BIN);
    }
    node_ = std::make_unique<client::Node>(domain_);
    states_ = std::make_unique<client::Writer<safewalk::RobotState>>(*node_);
    goals_ = std::make_unique<client::Writer<safewalk::WalkGoal>>(*node_);
    plans_ = std::make_unique<client::Reader<safewalk::WalkPlan>>(*node_);
    if (!states_->wait_for_match(10s) || !goals_->wait_for_match(10s) || !plans_->wait_for_match(10s)) {
      throw std::runtime_error("safewalk-server did not match within 10 s");
    }
    safewalk::WalkGoal goal;
    goal.robot_id(kRobot);
    goal.seq(1);
    goal.mode(safewalk::GOAL_VELOCITY);
    goal.velocity().x(0.3);
    goals_->write(goal);
    goals_->wait_for_acknowledgments(5s);
  }
  ~Harness() {
    kill(server_, SIGTERM);
    int status = 0;
    waitpid(server_, &status, 0);
  }

  // One lockstep period; returns (round trip ms, solve ms).
  std::pair<double, double> period() {
    safewalk::RobotState s;
    s.robot_id(kRobot);
    s.seq(++seq_);
    s.stamp(0.1 * static_cast<double>(seq_));
    s.support().side(safewalk::SIDE_LEFT);  // standing on the left foot at the origin, CoM above it
    s.support().start_time(s.stamp());
    s.support().duration(0.8);
    const auto t0 = std::chrono::steady_clock::now();
    states_->write(s);
    for (;;) {
      auto plan = plans_->wait_for_sample(5s);
      if (!plan) throw std::runtime_error("no plan within 5 s for state " + std::to_string(seq_));
      if (plan->state_seq() != seq_) continue;
      const auto t1 = std::chrono::steady_clock::now();
      return {std::chrono::duration<double, std::milli>(t1 - t0).count(), plan->stats().solve_ms()};
    }
  }

 private:
  int domain_;
  pid_t server_ = -1;
  std::uint64_t seq_ = 0;
  std::unique_ptr<client::Node> node_;
  std::unique_ptr<client::Writer<safewalk::RobotState>> states_;
  std::unique_ptr<client::Writer<safewalk::WalkGoal>> goals_;
  std::unique_ptr<client::Reader<safewalk::WalkPlan>> plans_;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

std::vector<double> g_overhead_ms;  // every period of the last run

void BM_StateToPlanOverhead(benchmark::State& state) {
  static Harness harness;  // one server for every run
  for (int i = 0; i < 20; ++i) harness.period();  // warm up (discovery, first solves)
  std::vector<double> overhead, round_trip, solve;
  for (auto _ : state) {
    const auto [rt, solve_ms] = harness.period();
    round_trip.push_back(rt);
    solve.push_back(solve_ms);
    overhead.push_back(rt - solve_ms);
    state.SetIterationTime((rt - solve_ms) * 1e-3);
  }
  state.counters["overhead_median_ms"] = percentile(overhead, 0.5);
  state.counters["overhead_p99_ms"] = percentile(overhead, 0.99);
  state.counters["overhead_max_ms"] = percentile(overhead, 1.0);
  state.counters["round_trip_median_ms"] = percentile(round_trip, 0.5);
  state.counters["solve_median_ms"] = percentile(solve, 0.5);
  g_overhead_ms = overhead;
}
BENCHMARK(BM_StateToPlanOverhead)->UseManualTime()->Iterations(2000)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "safewalk-bench-dds: %s\n", e.what());
    return 1;
  }
  benchmark::Shutdown();
  std::printf("dds overhead: median %.3f ms, p99 %.3f ms\n", percentile(g_overhead_ms, 0.5),
              percentile(g_overhead_ms, 0.99));
  return 0;
}
