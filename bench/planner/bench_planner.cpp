// safewalk-bench-planner: one MPC period (build + solve, warm-started by the
// receding horizon) in closed loop, without a crowd and with a 16-person crowd
// (section 8.2) under each strategy. Google Benchmark times the loop; the
// per-period distribution (median, p99) is printed at the end.
#include "safewalk/planner/model.hpp"
#include "safewalk/planner/planner.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

using namespace safewalk::planner;

namespace {

std::map<std::string, std::vector<double>> g_samples;  // family -> per-period ms

RobotState standing() {
  RobotState s;
  s.support.position = Vec2(0.0, 0.05);
  s.support.side = Side::Left;
  return s;
}

void advance(RobotState& s, const Plan& plan, const PlannerConfig& cfg) {
  const Vec2 j = plan.samples.empty() ? Vec2::Zero() : plan.samples.front().jerk;
  const AxisState x = integrate({s.com.x(), s.com_velocity.x(), s.com_acceleration.x()}, j.x(), cfg.mpc.tau);
  const AxisState y = integrate({s.com.y(), s.com_velocity.y(), s.com_acceleration.y()}, j.y(), cfg.mpc.tau);
  s.com = {x(0), y(0)};
  s.com_velocity = {x(1), y(1)};
  s.com_acceleration = {x(2), y(2)};
  s.stamp += cfg.mpc.tau;
  ++s.seq;
  s.step_elapsed += cfg.mpc.tau;
  if (!plan.footsteps.empty()) s.support.duration = plan.footsteps.front().duration;
  if (s.step_elapsed >= s.support.duration - 1e-9) {
    if (plan.footsteps.size() > 1) s.support = plan.footsteps[1];
    s.step_elapsed = 0.0;
  }
}

// A crowd of `m` people walking against the robot (section 8.2): uniform over
// x in [2, 12], y in [-4, 4]; v_x = -0.5, v_y ~ N(0, 0.2) (Box-Muller).
std::vector<Person> crowd(int m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uni = [&] { return (rng() >> 11) * (1.0 / 9007199254740992.0); };
  std::vector<Person> out;
  for (int k = 0; k < m; ++k) {
    Person p;
    p.id = k;
    p.position = Vec2(2 + 10 * uni(), -4 + 8 * uni());
    const double u1 = std::max(uni(), 1e-300), u2 = uni();
    p.velocity = Vec2(-0.5, 0.2 * std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2));
    p.radius = 0.5;
    out.push_back(p);
  }
  return out;
}

void run_period(benchmark::State& st, Strategy strategy, int persons, const std::string& family) {
  PlannerConfig cfg = load_config(std::string(SAFEWALK_SOURCE_CONFIG_DIR) + "/server.yaml");
  cfg.strategy = strategy;
  Planner planner(cfg);
  WalkGoal g;
  g.mode = GoalMode::Velocity;
  g.velocity = Vec2(0.5, 0.0);
  planner.set_goal(g);
  std::vector<Person> people = crowd(persons, 1);
  RobotState s = standing();
  auto& samples = g_samples[family];
  int k = 0;
  for (auto _ : st) {
    // 20 s episodes: restart from rest so the crowd keeps coming.
    if (k % 200 == 0) {
      st.PauseTiming();
      planner.reset();
      planner.set_goal(g);
      s = standing();
      people = crowd(persons, 1 + k / 200);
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
