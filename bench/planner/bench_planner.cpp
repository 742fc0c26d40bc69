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
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <map>
#include <string>
#include <vector>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

std::map<std::string, std::vector<double>> g_samples;  // family -> per-period ms

// The period's work in deterministic counts (Plan::stats summed over the
// period's solves), per family: iterations, active-set changes, solves.
struct PeriodWork {
  std::vector<double> iterations, changes, solves, wrong_rows;
  std::uint64_t periodic_guesses = 0, periodic_certified = 0;  // fixed-timing solves (SolveStats)
};
std::map<std::string, PeriodWork> g_work;
constexpr int kDefaultPeriods = 2000;  // periods per family (--periods N)
int g_periods = kDefaultPeriods;

std::map<std::string, std::vector<double>> g_newton;  // family -> Newton iterations per period (Safe SQP)
// Safe SQP: per period, the factorizations (the main problem's active-set
// changes) and their lower bound (SqpStats; docs/safe_sqp.md, "Counters").
std::map<std::string, std::vector<double>> g_factorizations, g_lower_bound;

// --dump-plans FILE: every plan of every family run (status, tau, samples,
// footsteps, then its stopping continuation's samples and footsteps, %.17g),
// to compare the plans of two builds on the same episodes (docs/safe_sqp.md,
// "Cost"; docs/planner.md, "The stopping continuation"). Lines "s" and "f"
// are the published plan, "ss" and "sf" its continuation.
std::FILE* g_dump = nullptr;

void dump_plan(const std::string& family, int period, const Plan& p) {
  std::fprintf(g_dump, "%s %d %d tau %.17g\n", family.c_str(), period, static_cast<int>(p.status), p.tau);
  for (const PlanSample& q : p.samples)
    std::fprintf(g_dump, "s %.17g %.17g %.17g %.17g %.17g %.17g\n", q.com.x(), q.com.y(), q.com_velocity.x(),
                 q.com_velocity.y(), q.cop.x(), q.cop.y());
  for (const Footstep& f : p.footsteps)
    std::fprintf(g_dump, "f %.17g %.17g %.17g %.17g\n", f.position.x(), f.position.y(), f.theta, f.duration);
  for (const PlanSample& q : p.stop_samples)
    std::fprintf(g_dump, "ss %.17g %.17g %.17g %.17g %.17g %.17g\n", q.com.x(), q.com.y(), q.com_velocity.x(),
                 q.com_velocity.y(), q.cop.x(), q.cop.y());
  for (const Footstep& f : p.stop_footsteps)
    std::fprintf(g_dump, "sf %.17g %.17g %.17g %.17g\n", f.position.x(), f.position.y(), f.theta, f.duration);
}

// `adjust` (if any) changes the shipped configuration (the Safe SQP family).
void run_period(benchmark::State& st, Strategy strategy, int persons, const std::string& family,
                void (*adjust)(PlannerConfig&) = nullptr) {
  PlannerConfig cfg = load_config(std::string(SAFEWALK_SOURCE_CONFIG_DIR) + "/server.yaml");
  cfg.strategy = strategy;
  if (adjust) adjust(cfg);
  const bool sqp = cfg.mpc.step_duration_interval > 0.0 || cfg.mpc.step_rotation_interval > 0.0;
  Planner planner(cfg);
  WalkGoal g;
  g.mode = GoalMode::Velocity;
  g.velocity = Vec2(0.5, 0.0);
  planner.set_goal(g);
  std::vector<Person> people = oncoming_crowd(persons, 1);
  RobotState s = standing_state();
  auto& samples = g_samples[family];
  PeriodWork& work = g_work[family];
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
    if (sqp) {
      g_newton[family].push_back(p.sqp.newton_iterations);
      g_factorizations[family].push_back(p.sqp.factorizations);
      g_lower_bound[family].push_back(p.sqp.factorization_lower_bound);
    }
    if (g_dump) dump_plan(family, k, p);
    work.iterations.push_back(p.stats.iterations);
    work.changes.push_back(p.stats.active_set_changes);
    work.solves.push_back(p.stats.solves);
    work.wrong_rows.push_back(p.stats.guess_wrong_rows);
    work.periodic_guesses += p.stats.periodic_guesses;
    work.periodic_certified += p.stats.periodic_certified;
    benchmark::DoNotOptimize(p.samples.data());
    st.PauseTiming();
    advance(s, p, cfg);
    for (auto& q : people) q.position += p.tau * q.velocity;  // the plan's period (Safe SQP: its tau)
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
// The period of safewalk-eval --no-continuation: the strategy's solves alone.
void no_continuation(PlannerConfig& cfg) { cfg.stopping_continuation = false; }
void BM_PeriodCrowd16NoContinuation(benchmark::State& st) {
  run_period(st, Strategy::Mitigation, 16, "period, 16 people (mitigation, no continuation)", no_continuation);
}
void BM_PeriodCrowd16Relaxed(benchmark::State& st) {
  run_period(st, Strategy::MitigationRelaxed, 16, "period, 16 people (mitigation_relaxed)");
}

// Safe SQP (docs/safe_sqp.md): table 8.9's boxes (N_s dtau = 80 ms, 30
// degrees, tau in [0.05, 0.15] s) and its warm start (8.2)-(8.3)
// (two_steps), the robot following each plan's tau; the same episodes as
// above.
void table_8_9(PlannerConfig& cfg) {
  cfg.mpc.step_duration_interval = 0.08;
  cfg.mpc.step_rotation_interval = 30.0;
  cfg.mpc.tau_min = 0.05;
  cfg.mpc.tau_max = 0.15;
  cfg.sqp.warm_start = SqpWarmStart::TwoSteps;
}
void BM_SqpTable89NoCrowd(benchmark::State& st) {
  run_period(st, Strategy::Mitigation, 0, "Safe SQP table 8.9, no crowd (mitigation)", table_8_9);
}
void BM_SqpTable89Crowd16(benchmark::State& st) {
  run_period(st, Strategy::Mitigation, 16, "Safe SQP table 8.9, 16 people (mitigation)", table_8_9);
}

void register_families() {
  const std::pair<const char*, void (*)(benchmark::State&)> families[] = {
      {"BM_PeriodNoCrowd", BM_PeriodNoCrowd},
      {"BM_PeriodNoCrowdEmergency", BM_PeriodNoCrowdEmergency},
      {"BM_PeriodCrowd16Mitigation", BM_PeriodCrowd16Mitigation},
      {"BM_PeriodCrowd16Emergency", BM_PeriodCrowd16Emergency},
      {"BM_PeriodCrowd16Relaxed", BM_PeriodCrowd16Relaxed},
      {"BM_PeriodCrowd16NoContinuation", BM_PeriodCrowd16NoContinuation},
      {"BM_SqpTable89NoCrowd", BM_SqpTable89NoCrowd},
      {"BM_SqpTable89Crowd16", BM_SqpTable89Crowd16},
  };
  for (const auto& [name, fn] : families)
    benchmark::RegisterBenchmark(name, fn)->Iterations(g_periods)->Unit(benchmark::kMicrosecond);
}

// Takes "--periods N" or "--periods=N" (and "--dump-plans FILE") out of
// argv (Google Benchmark's own flags stay); false with a message on a bad value.
bool take_periods_flag(int& argc, char** argv) {
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    std::string value;
    if (a == "--dump-plans" && i + 1 < argc) {
      g_dump = std::fopen(argv[++i], "w");
      if (!g_dump) {
        std::fprintf(stderr, "safewalk-bench-planner: --dump-plans: cannot write '%s'\n", argv[i]);
        return false;
      }
      continue;
    }
    if (a == "--periods" && i + 1 < argc) value = argv[++i];
    else if (a.rfind("--periods=", 0) == 0) value = a.substr(10);
    else {
      argv[out++] = argv[i];
      continue;
    }
    char* end = nullptr;
    const long v = std::strtol(value.c_str(), &end, 10);
    if (value.empty() || *end != '\0' || v < 1 || v > 1000000) {
      std::fprintf(stderr, "safewalk-bench-planner: --periods: expected an integer in [1, 1000000], got '%s'\n",
                   value.c_str());
      return false;
    }
    g_periods = static_cast<int>(v);
  }
  argc = out;
  return true;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

}  // namespace

int main(int argc, char** argv) {
  if (!take_periods_flag(argc, argv)) return 2;
  register_families();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (g_dump) std::fclose(g_dump);
  std::printf("\nper-period build + solve (planner.plan), closed loop, warm-started:\n");
  for (const auto& [family, v] : g_samples)
    std::printf("%s: median %.3f ms, p99 %.3f ms, max %.3f ms over %zu periods\n", family.c_str(),
                percentile(v, 0.5), percentile(v, 0.99), percentile(v, 1.0), v.size());
  std::printf("\nper-period solver work (Plan::stats summed over the period's solves), median / p99 / max:\n");
  for (const auto& [family, w] : g_work) {
    double it = 0, ch = 0, wr = 0;
    for (double x : w.iterations) it += x;
    for (double x : w.changes) ch += x;
    for (double x : w.wrong_rows) wr += x;
    std::printf("%s: iterations %.0f / %.0f / %.0f, changes %.0f / %.0f / %.0f, solves %.0f / %.0f / %.0f, "
                "mean iterations %.1f, mean changes %.1f, mean wrong rows of the guesses %.1f, "
                "periodic guesses %llu (certified %llu)\n",
                family.c_str(), percentile(w.iterations, 0.5), percentile(w.iterations, 0.99),
                percentile(w.iterations, 1.0), percentile(w.changes, 0.5), percentile(w.changes, 0.99),
                percentile(w.changes, 1.0), percentile(w.solves, 0.5), percentile(w.solves, 0.99),
                percentile(w.solves, 1.0), it / static_cast<double>(w.iterations.size()),
                ch / static_cast<double>(w.changes.size()), wr / static_cast<double>(w.wrong_rows.size()),
                static_cast<unsigned long long>(w.periodic_guesses),
                static_cast<unsigned long long>(w.periodic_certified));
  }
  // Safe SQP against the fixed-timing period of the same run (wall clock: an indication).
  const auto ratio = [&](const char* sqp, const char* fixed, double q) {
    if (!g_samples.count(sqp) || !g_samples.count(fixed)) return;
    const double a = percentile(g_samples[sqp], q), b = percentile(g_samples[fixed], q);
    std::printf("%s / %s: %s ratio %.2f\n", sqp, fixed, q == 0.5 ? "median" : "p99", b > 0 ? a / b : 0.0);
  };
  ratio("Safe SQP table 8.9, no crowd (mitigation)", "period, no crowd (mitigation)", 0.5);
  ratio("Safe SQP table 8.9, 16 people (mitigation)", "period, 16 people (mitigation)", 0.99);
  for (const auto& [family, v] : g_newton)
    std::printf("%s: Newton iterations per period median %.0f, p99 %.0f, max %.0f\n", family.c_str(),
                percentile(v, 0.5), percentile(v, 0.99), percentile(v, 1.0));
  for (const auto& [family, f] : g_factorizations) {
    const std::vector<double>& lb = g_lower_bound[family];
    std::size_t one = 0, zero = 0;
    for (double x : f) one += x <= 1.0;
    for (double x : lb) zero += x == 0.0;
    std::printf("%s: factorizations median %.0f, p99 %.0f; lower bound median %.0f; at most one factorization "
                "%.0f%%, lower bound 0 %.0f%%\n",
                family.c_str(), percentile(f, 0.5), percentile(f, 0.99), percentile(lb, 0.5),
                100.0 * static_cast<double>(one) / static_cast<double>(f.size()),
                100.0 * static_cast<double>(zero) / static_cast<double>(lb.size()));
  }
  return 0;
}
