// safewalk-bench-planner: one MPC period (build + solve, warm-started by the
// receding horizon) in closed loop, without a crowd and with a 16-person crowd
// (section 8.2) under each strategy. Google Benchmark times the loop; the
// per-period distribution (median, p99, max) is printed at the end.
#include "closed_loop.hpp"  // tests/planner: the minimal robot and the oncoming crowd, shared with the tests
#include "model.hpp"
#include "safewalk/planner/planner.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

std::map<std::string, std::vector<double>> g_samples;  // family -> per-period ms

void run_period(benchmark::State& st, Strategy strategy, int persons, const std::string& family) {
  PlannerConfig cfg = load_config(std::string(SAFEWALK_SOURCE_CONFIG_DIR) + "/server.yaml");
  cfg.strategy = strategy;
  Planner planner(cfg);
  WalkGoal g;
  g.mode = GoalMode::Velocity;
  g.velocity = Vec2(0.5, 0.0);
  planner.set_goal(g);
  std::vector<Person> people = oncoming_crowd(persons, 1);
  RobotState s = standing_state();
  auto& samples = g_samples[family];
  int k = 0;
  for (auto _ : st) {
    // 20 s episodes: restart from rest so the crowd keeps coming.
    if (k % 200 == 0) {
      st.PauseTiming();
      planner.reset();
      planner.set_goal(g);
      s = standing_state();
      people = oncoming_crowd(persons, 1 + k / 200);
      st.ResumeTiming();
    }
    CrowdObservation o;
    o.stamp = s.stamp;
    o.people = people;
    planner.set_crowd(o);
    const auto t0 = std::chrono::steady_clock::now();
    const Plan& p = planner.plan(s);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    samples.push_back(ms);
    benchmark::DoNotOptimize(p.samples.data());
    st.PauseTiming();
    advance(s, p, cfg);
    for (auto& q : people) q.position += cfg.mpc.tau * q.velocity;
    ++k;
    st.ResumeTiming();
  }
}

void BM_PeriodNoCrowd(benchmark::State& st) { run_period(st, Strategy::Mitigation, 0, "period, no crowd (mitigation)"); }
void BM_PeriodNoCrowdEmergency(benchmark::State& st) {
  run_period(st, Strategy::EmergencyStop, 0, "period, no crowd (emergency_stop)");
}
void BM_PeriodCrowd16Mitigation(benchmark::State& st) {
  run_period(st, Strategy::Mitigation, 16, "period, 16 people (mitigation)");
}
void BM_PeriodCrowd16Emergency(benchmark::State& st) {
  run_period(st, Strategy::EmergencyStop, 16, "period, 16 people (emergency_stop)");
}
void BM_PeriodCrowd16Relaxed(benchmark::State& st) {
  run_period(st, Strategy::MitigationRelaxed, 16, "period, 16 people (mitigation_relaxed)");
}

BENCHMARK(BM_PeriodNoCrowd)->Iterations(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PeriodNoCrowdEmergency)->Iterations(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PeriodCrowd16Mitigation)->Iterations(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PeriodCrowd16Emergency)->Iterations(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PeriodCrowd16Relaxed)->Iterations(2000)->Unit(benchmark::kMicrosecond);

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\nper-period build + solve (planner.plan), closed loop, warm-started:\n");
  for (const auto& [family, v] : g_samples)
    std::printf("%s: median %.3f ms, p99 %.3f ms, max %.3f ms over %zu periods\n", family.c_str(),
                percentile(v, 0.5), percentile(v, 0.99), percentile(v, 1.0), v.size());
  return 0;
}
