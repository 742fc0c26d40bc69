// safewalk-bench-solver: LexLsSolver on problems shaped like the walking MPC
// (about 40 variables, about 300 inequality rows), cold and warm-started
// (previous solution and active set shifted by one sample), against Ipopt on
// the same problems, in the same run. Families:
//   one_level_*   : Hierarchy 1 (one constraint level: feasibility + collisions
//                   + capture point; then the objective level)
//   hierarchy20_* : the hierarchy of time, 20 levels (feasibility, one
//                   collision level per sample, objectives)
//   walking_*     : Hierarchy 1 with nobody near (the thesis's first scenario
//                   of section 8.3.3: the walk becomes periodic and the
//                   shifted guess nearly exact)
//   *_exact_guess : warm-started from the problem's own answer (the floor of
//                   a warm solve, whatever the guessing)
// --no_residuals: Settings::compute_residuals off (Info's residuals not computed).
// --dump_answers FILE: every solve's answer written out (see dump_answers), nothing timed;
//   with --identification_levels K, by solvers with Settings::identification_levels = K.
// *_phase: the 20-level families with the identification phase on every level.
// At the end, one line per family:
//   <family>: <median solver time> vs Ipopt <median Ipopt time>: <ratio>x
#include "safewalk/solver/lexls.hpp"
#include "support/ipopt_cascade.hpp"
#include "support/walking_mpc.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace sw = safewalk::solver;

namespace {

constexpr int kPeriods = 60;  // closed-loop periods recorded per family
constexpr int kSkip = 5;      // start-up transient (robot at rest) not benchmarked

// A period's problem, its shifted guess and its own answer (the exact guess).
using Sample = sw::testing::ClosedLoopPeriod;

// A closed-loop run of the MPC: each period's problem with the shifted guess.
enum class Family { OneLevel, Hierarchy20, Walking };

std::vector<Sample> record(Family f) {
  sw::testing::WalkingMpcOptions o;
  o.hierarchy_of_time = f == Family::Hierarchy20;
  if (f == Family::Walking) o.people = 0;
  // The 20-level closed loop is recorded by the cascade alone (no
  // identification phase): its degenerate optima make the loop's answers
  // depend on the solver's path, and the family stays the same problems
  // whatever the phase does.
  sw::Settings settings;
  if (f == Family::Hierarchy20) settings.identification_weight = 0.0;
  return sw::testing::closed_loop(o, settings, kPeriods, kSkip);
}

const std::vector<Sample>& family(Family f) {
  static const std::vector<Sample> one = record(Family::OneLevel);
  static const std::vector<Sample> twenty = record(Family::Hierarchy20);
  static const std::vector<Sample> walking = record(Family::Walking);
  return f == Family::OneLevel ? one : f == Family::Hierarchy20 ? twenty : walking;
}

std::map<std::string, std::vector<double>>& times() {
  static std::map<std::string, std::vector<double>> t;
  return t;
}

// Cold (no guess), Shifted (the MPC's warm start), Exact (the problem's own
// final active set and x: the floor of a warm solve, whatever the guessing).
enum class Start { Cold, Shifted, Exact };

// Settings::compute_residuals of the LexLsSolver benchmarks (--no_residuals:
// off, to measure what Info's residuals cost).
bool g_compute_residuals = true;

// Settings::identification_levels of the *_phase families (the identification
// phase on every level of the hierarchy of time), and of the others.
constexpr int kPhaseLevels = 64;
const int kDefaultLevels = sw::Settings{}.identification_levels;

void BM_LexLs(benchmark::State& state, Family fam, Start start, const std::string& name, bool identification,
              int identification_levels) {
  const auto& samples = family(fam);
  sw::Settings settings;
  if (!identification) settings.identification_weight = 0.0;
  settings.identification_levels = identification_levels;
  settings.compute_residuals = g_compute_residuals;
  sw::LexLsSolver solver(settings);
  for (const Sample& s : samples) solver.solve(s.problem);  // size the buffers
  std::vector<double>& t = times()[name];
  std::size_t i = 0;
  int changes = 0, iterations = 0, statuses_ok = 0, certified = 0;
  for (auto _ : state) {
    const Sample& s = samples[i++ % samples.size()];
    sw::WarmStart ws;
    if (start == Start::Shifted) ws = {&s.as_guess, &s.x_guess};
    if (start == Start::Exact) ws = {&s.as_final, &s.x_final};
    const auto t0 = std::chrono::steady_clock::now();
    const sw::Result& r = solver.solve(s.problem, ws);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.x.data());
    t.push_back(dt);
    changes += r.info.active_set_changes;
    iterations += r.info.iterations;
    statuses_ok += r.info.status == sw::Status::Solved;
    certified += r.info.certified_levels >= static_cast<int>(s.problem.levels.size()) && r.info.level_iterations == 0;
  }
  state.counters["changes"] = benchmark::Counter(changes, benchmark::Counter::kAvgIterations);
  state.counters["iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
  state.counters["solved"] = benchmark::Counter(statuses_ok, benchmark::Counter::kAvgIterations);
  // the share of solves whose candidate was the answer (certified, no cascade iteration)
  state.counters["certified"] = benchmark::Counter(certified, benchmark::Counter::kAvgIterations);
}

void BM_Ipopt(benchmark::State& state, Family fam, const std::string& name) {
  const auto& samples = family(fam);
  std::vector<double>& t = times()[name];
  std::size_t i = 0;
  for (auto _ : state) {
    const Sample& s = samples[i++ % samples.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = sw::testing::solve_with_ipopt(s.problem, 1e-8);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.x.data());
    t.push_back(dt);
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string human(double s) {
  char buf[64];
  if (s < 1e-3) std::snprintf(buf, sizeof buf, "%.1f us", s * 1e6);
  else std::snprintf(buf, sizeof buf, "%.3f ms", s * 1e3);
  return buf;
}

// --dump_answers FILE: every family's solves (cold, shifted, exact guess), one
// line each with the status, counters, Info's residuals and x in hexadecimal
// floating point, to compare two builds of the solver bit for bit.
int dump_answers(const char* path, int identification_levels) {
  std::FILE* f = std::fopen(path, "w");
  if (f == nullptr) {
    std::fprintf(stderr, "cannot write %s\n", path);
    return 1;
  }
  const std::pair<const char*, Family> fams[] = {
      {"one_level", Family::OneLevel}, {"hierarchy20", Family::Hierarchy20}, {"walking", Family::Walking}};
  const std::pair<const char*, Start> starts[] = {{"cold", Start::Cold}, {"shifted", Start::Shifted}, {"exact", Start::Exact}};
  for (const auto& [fname, fam] : fams)
    for (const auto& [sname, start] : starts) {
      sw::Settings settings;
      settings.identification_levels = identification_levels;
      sw::LexLsSolver solver(settings);
      int i = 0;
      for (const Sample& s : family(fam)) {
        sw::WarmStart ws;
        if (start == Start::Shifted) ws = {&s.as_guess, &s.x_guess};
        if (start == Start::Exact) ws = {&s.as_final, &s.x_final};
        const sw::Result& r = solver.solve(s.problem, ws);
        std::fprintf(f, "%s %s %d status=%d it=%d changes=%d certified=%d level_it=%d kkt=%a primal=%a x=", fname, sname,
                     i++, static_cast<int>(r.info.status), r.info.iterations, r.info.active_set_changes,
                     r.info.certified_levels, r.info.level_iterations, r.info.kkt_residual, r.info.primal_residual);
        for (int j = 0; j < r.x.size(); ++j) std::fprintf(f, "%a ", r.x[j]);
        std::fprintf(f, "\n");
      }
    }
  std::fclose(f);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int dump_levels = sw::Settings{}.identification_levels;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--identification_levels") dump_levels = std::max(2, std::atoi(argv[i + 1]));
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--dump_answers") return dump_answers(argv[i + 1], dump_levels);
  const int n_one = static_cast<int>(family(Family::OneLevel).size());
  const int n_hot = static_cast<int>(family(Family::Hierarchy20).size());
  const int n_walk = static_cast<int>(family(Family::Walking).size());
  using F = Family;
  const auto us = benchmark::kMicrosecond;
  benchmark::RegisterBenchmark("one_level_cold", BM_LexLs, F::OneLevel, Start::Cold, std::string("one_level_cold"), true, kDefaultLevels)
      ->Iterations(20 * n_one)->Unit(us);
  benchmark::RegisterBenchmark("one_level_warm", BM_LexLs, F::OneLevel, Start::Shifted, std::string("one_level_warm"), true, kDefaultLevels)
      ->Iterations(20 * n_one)->Unit(us);
  benchmark::RegisterBenchmark("hierarchy20_cold", BM_LexLs, F::Hierarchy20, Start::Cold, std::string("hierarchy20_cold"), true, kDefaultLevels)
      ->Iterations(5 * n_hot)->Unit(us);
  benchmark::RegisterBenchmark("hierarchy20_warm", BM_LexLs, F::Hierarchy20, Start::Shifted, std::string("hierarchy20_warm"), true, kDefaultLevels)
      ->Iterations(5 * n_hot)->Unit(us);
  benchmark::RegisterBenchmark("walking_cold", BM_LexLs, F::Walking, Start::Cold, std::string("walking_cold"), true, kDefaultLevels)
      ->Iterations(20 * n_walk)->Unit(us);
  benchmark::RegisterBenchmark("walking_warm", BM_LexLs, F::Walking, Start::Shifted, std::string("walking_warm"), true, kDefaultLevels)
      ->Iterations(20 * n_walk)->Unit(us);
  // Warm-started from the exact answer: what a solve costs when nothing is left to find.
  benchmark::RegisterBenchmark("one_level_exact_guess", BM_LexLs, F::OneLevel, Start::Exact,
                               std::string("one_level_exact_guess"), true, kDefaultLevels)
      ->Iterations(20 * n_one)->Unit(us);
  benchmark::RegisterBenchmark("walking_exact_guess", BM_LexLs, F::Walking, Start::Exact,
                               std::string("walking_exact_guess"), true, kDefaultLevels)
      ->Iterations(20 * n_walk)->Unit(us);
  benchmark::RegisterBenchmark("hierarchy20_exact_guess", BM_LexLs, F::Hierarchy20, Start::Exact,
                               std::string("hierarchy20_exact_guess"), true, kDefaultLevels)
      ->Iterations(20 * n_hot)->Unit(us);
  // The same two-level families without the identification phase (Settings::identification_weight = 0),
  // the reference of the phase's speed-up in this process.
  for (const auto& [fname, fam] : {std::pair<std::string, F>{"one_level", F::OneLevel}, {"walking", F::Walking}})
    for (const bool warm : {false, true}) {
      const std::string nm = fname + (warm ? "_warm" : "_cold") + "_no_identification";
      const int reps = 20 * static_cast<int>(family(fam).size());
      benchmark::RegisterBenchmark(nm.c_str(), BM_LexLs, fam, warm ? Start::Shifted : Start::Cold, nm, false, kDefaultLevels)->Iterations(reps)->Unit(us);
    }
  // The hierarchy of time with the identification phase on its 20 levels
  // (Settings::identification_levels), against the same families without it.
  for (const auto& [nm, start, reps] : {std::tuple<std::string, Start, int>{"hierarchy20_cold_phase", Start::Cold, 5},
                                        {"hierarchy20_warm_phase", Start::Shifted, 5},
                                        {"hierarchy20_exact_guess_phase", Start::Exact, 20}})
    benchmark::RegisterBenchmark(nm.c_str(), BM_LexLs, F::Hierarchy20, start, nm, true, kPhaseLevels)
        ->Iterations(reps * n_hot)->Unit(us);
  benchmark::RegisterBenchmark("one_level_ipopt", BM_Ipopt, F::OneLevel, std::string("ipopt_one"))
      ->Iterations(n_one)->Unit(us);
  benchmark::RegisterBenchmark("hierarchy20_ipopt", BM_Ipopt, F::Hierarchy20, std::string("ipopt_hot"))
      ->Iterations(n_hot)->Unit(us);
  benchmark::RegisterBenchmark("walking_ipopt", BM_Ipopt, F::Walking, std::string("ipopt_walk"))
      ->Iterations(n_walk)->Unit(us);
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--no_residuals") {
      g_compute_residuals = false;
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      break;
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  std::printf("\nmedians over %d one-level, %d 20-level and %d walking closed-loop MPC problems:\n", n_one, n_hot,
              n_walk);
  const struct {
    const char* fam;
    const char* ipopt;
  } rows[] = {{"one_level_cold", "ipopt_one"},
              {"one_level_warm", "ipopt_one"},
              {"hierarchy20_cold", "ipopt_hot"},
              {"hierarchy20_warm", "ipopt_hot"},
              {"walking_cold", "ipopt_walk"},
              {"walking_warm", "ipopt_walk"}};
  for (const auto& r : rows) {
    if (times()[r.fam].empty() || times()[r.ipopt].empty()) continue;
    const double a = median(times()[r.fam]), b = median(times()[r.ipopt]);
    std::printf("%s: %s vs Ipopt %s: %.1fx\n", r.fam, human(a).c_str(), human(b).c_str(), b / a);
  }
  std::printf("\nidentification phase (two-level problems), median with / without:\n");
  for (const char* fam : {"one_level_cold", "one_level_warm", "walking_cold", "walking_warm"}) {
    const std::string ref = std::string(fam) + "_no_identification";
    if (times()[fam].empty() || times()[ref].empty()) continue;
    const double a = median(times()[fam]), b = median(times()[ref]);
    std::printf("%s: %s with, %s without: %.2fx\n", fam, human(a).c_str(), human(b).c_str(), b / a);
  }
  std::printf("\nidentification phase on the 20 levels (identification_levels %d), median with / without:\n",
              kPhaseLevels);
  for (const char* fam : {"hierarchy20_cold", "hierarchy20_warm", "hierarchy20_exact_guess"}) {
    const std::string with = std::string(fam) + "_phase";
    if (times()[fam].empty() || times()[with].empty()) continue;
    const double a = median(times()[with]), b = median(times()[fam]);
    std::printf("%s: %s with, %s without: %.2fx\n", fam, human(a).c_str(), human(b).c_str(), b / a);
  }
  std::printf("\nwarm start from the shifted guess vs from the exact answer (the floor of a warm solve):\n");
  for (const char* fam : {"one_level", "hierarchy20", "walking"}) {
    const std::string shifted = std::string(fam) + "_warm", exact = std::string(fam) + "_exact_guess";
    if (times()[shifted].empty() || times()[exact].empty()) continue;
    const double a = median(times()[shifted]), b = median(times()[exact]);
    std::printf("%s: %s shifted, %s exact: %.2fx\n", fam, human(a).c_str(), human(b).c_str(), a / b);
  }
  // The hierarchy of time from its exact answer against the two-level exact
  // solve: what certifying 20 levels costs beyond certifying two.
  if (!times()["hierarchy20_exact_guess"].empty() && !times()["one_level_exact_guess"].empty()) {
    const double a = median(times()["hierarchy20_exact_guess"]), b = median(times()["one_level_exact_guess"]);
    std::printf("\nexact guess, 20 levels vs two levels: %s vs %s: %.2fx\n", human(a).c_str(), human(b).c_str(),
                a / b);
  }
  return 0;
}
