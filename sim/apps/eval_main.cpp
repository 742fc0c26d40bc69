// safewalk-eval — batch evaluation of a controller configuration over seeded
// crowds, in process (no DDS): section 8.2 of the thesis.
//
//   safewalk-eval --strategy mitigation --crowds 100 --seed 1 --persons 16
//       --crowd-speed 0.5 --horizon 1.8 --fov 4 --dp 0 --dv 0 --jobs 2 --out out/eval
//   safewalk-eval --replay out/eval --crowd 7 --log out/eval/run7.jsonl
//   safewalk-eval --map hall ...     static obstacles for every run (name or path of an OctoMap);
//                                    --replay then also writes LOG.map.json (the map's footprint)
//   safewalk-eval merge --out out/all out/shard0 out/shard1
//   safewalk-eval ... --pos-noise 0.05 --vel-noise 0.1 --miss-prob 0.1 --miss-periods 3 --latency 0.2
//       --occlusion all --occlusion-rays 5 --occlusion-fraction 0.6    the sensor (docs/perception.md)
//   safewalk-eval pool --out out/pooled out/seed1 out/seed2 out/seed3   one summary of several seeds
//   safewalk-eval compare --out paired.json --a out/a1 out/a2 --b out/b1 out/b2
//                                    paired comparison on the same crowds (McNemar, paired bootstrap)
//   safewalk-eval --crowd-model social_force|orca [--group-sizes 6 3 1] [--standing-fraction 0.1] ...
#include "safewalk/planner/config.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/sim/eval_io.hpp"
#include "safewalk/sim/evaluation.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/scenario.hpp"

#include "safewalk/cli.hpp"
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <unistd.h>

namespace {

using namespace safewalk;

// One progress line on stderr, rewritten in place (throttled).
class ProgressLine {
  static constexpr double kTtyEvery = 0.2;    // s between lines on a terminal
  static constexpr double kFileEvery = 5.0;   // s between lines into a file or pipe

 public:
  ProgressLine() : start_(std::chrono::steady_clock::now()), tty_(isatty(STDERR_FILENO) != 0) {}
  void operator()(std::size_t done, std::size_t total, std::size_t failures) {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double every = tty_ ? kTtyEvery : kFileEvery;
    if (done != total && last_ && elapsed - *last_ < every) return;
    last_ = elapsed;
    const double eta = done ? elapsed / static_cast<double>(done) * static_cast<double>(total - done) : 0.0;
    std::fprintf(stderr, "%s[safewalk-eval] %zu/%zu runs, %zu failed, %.1f s elapsed, ETA %.0f s   %s",
                 tty_ ? "\r" : "", done, total, failures, elapsed, eta,
                 (tty_ && done != total) ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  std::chrono::steady_clock::time_point start_;
  bool tty_;
  std::optional<double> last_;  // elapsed s at the last line, none before the first
};

void print_summary(const std::string& summary_text, const std::string& dir,
                   const char* files = "{runs.csv,summary.json,crowds.jsonl,runs.jsonl,params.json}") {
  const auto s = nlohmann::json::parse(summary_text);
  // A figure with its 95% interval (summary.json's ci95), "-" when null.
  auto num = [&](const char* key) {
    if (s[key].is_null()) return std::string("-");
    char text[96];
    const auto& ci = s["ci95"];
    if (ci.contains(key))
      std::snprintf(text, sizeof text, "%.3g [%.3g, %.3g]", s[key].get<double>(), ci[key][0].get<double>(),
                    ci[key][1].get<double>());
    else
      std::snprintf(text, sizeof text, "%.3g", s[key].get<double>());
    return std::string(text);
  };
  std::cout << "runs " << s["runs"] << ", failures " << s["failures"] << " (rate "
            << num("failure_rate") << "), collisions " << s["collisions"] << " (rate "
            << num("collision_rate") << ")\n"
            << "median anticipation time " << num("median_anticipation_time")
            << " s, median collision velocity robot " << num("median_robot_collision_velocity")
            << " / person " << num("median_person_collision_velocity") << " m/s, false alarms "
            << s["false_alarms"] << "\n"
            << "median progress " << num("median_progress") << " m, went backwards " << s["backward_runs"]
            << " (rate " << num("backward_rate") << "), median smallest clearance to a person "
            << num("median_min_person_clearance") << " m, median time within d_ref "
            << num("median_comfort_time") << " s\n";
  if (s["position_goal_runs"].get<int>() > 0)
    std::cout << "goals reached " << s["goals_reached"] << " of " << s["position_goal_runs"] << " (rate "
              << num("goal_reached_rate") << "), median time to goal " << num("median_time_to_goal") << " s\n";
  std::cout << "(brackets: 95% intervals, Wilson for rates, bootstrap for medians)\n";
  if (s["solve_ms"]["count"].get<int>() > 0)
    std::cout << "solve ms p50 " << s["solve_ms"]["p50"] << " p90 " << s["solve_ms"]["p90"]
              << " p99 " << s["solve_ms"]["p99"] << " max " << s["solve_ms"]["max"] << "\n";
  std::cout << "wrote " << dir << "/" << files << "\n";
}

constexpr int kMaxJobs = 1024;        // more worker threads than any machine here has cores
constexpr int kMaxCrowds = 10000000;  // 10^7 crowds: far beyond any evaluation (100 in the thesis)
constexpr double kMaxLateralStd = 5.0;  // m/s: a wider spread of sideways speeds is not people walking

// --shard I/K: two integers, 0 <= I < K; "" when valid, else why not.
std::string shard_error(const std::string& shard, int* index = nullptr, int* count = nullptr) {
  const auto slash = shard.find('/');
  std::size_t used_i = 0, used_k = 0;
  int i = -1, k = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument(shard);
    i = std::stoi(shard.substr(0, slash), &used_i);
    k = std::stoi(shard.substr(slash + 1), &used_k);
  } catch (const std::exception&) {
    return "expects I/K (e.g. 0/4), got '" + shard + "'";
  }
  if (used_i != slash || used_k != shard.size() - slash - 1)
    return "expects I/K (e.g. 0/4), got '" + shard + "'";
  if (k < 1 || i < 0 || i >= k) return "expects I/K with 0 <= I < K, got '" + shard + "'";
  if (index) *index = i;
  if (count) *count = k;
  return "";
}

// --seed: a decimal integer in [0, 2^64 - 1] (CLI11 alone wraps "-1" and
// 2^64 around); "" when valid, else why not.
std::string seed_error(const std::string& seed) {
  const std::string why = "expects an integer in [0, 18446744073709551615], got '" + seed + "'";
  if (seed.empty() || seed.find_first_not_of("0123456789") != std::string::npos) return why;
  try {
    (void)std::stoull(seed);
  } catch (const std::out_of_range&) {
    return why;
  }
  return "";
}

// --out: a folder that exists or can be created (created here, before any
// crowd runs); "" when fine, else why not.
std::string out_error(const std::string& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) return "'" + out + "' is a file, not a folder";
  fs::create_directories(out, ec);
  if (ec) return "'" + out + "' cannot be created: " + ec.message();
  if (access(out.c_str(), W_OK) != 0) return "'" + out + "' is not writable";
  return "";
}

// The command line: an evaluation's parameters, or --replay, or merge.
struct Options {
  sim::EvalParams params;
  int jobs = 1;
  std::string out = "out/eval";
  std::string shard;
  std::string replay_dir, log_file;
  int replay_crowd = -1;
  std::string merge_out;
  std::vector<std::string> shard_dirs;
  std::string occlusion = "none";  ///< --occlusion, into params.sensor.occlusion
  std::string crowd_model = "inattentive";  ///< --crowd-model, into params.crowd_model.kind
  std::string pool_out, compare_out;
  std::vector<std::string> pool_dirs, compare_a, compare_b;
  bool no_continuation = false;  ///< --no-continuation, into params.stopping_continuation
};

// The subcommands besides the evaluation itself.
struct Commands {
  CLI::App* merge = nullptr;
  CLI::App* pool = nullptr;
  CLI::App* compare = nullptr;
};

// ---- perception: the sensor model of every run (sim/perception.hpp) ----
void add_sensor_options(CLI::App& app, Options& o) {
  sim::SensorModel& m = o.params.sensor;
  app.add_option("--pos-noise", m.position_noise, "perception: position noise, std per axis, m")
      ->capture_default_str()
      ->check(CLI::Range(0.0, sim::kMaxPerceptionNoise));
  app.add_option("--vel-noise", m.velocity_noise, "perception: velocity noise, std per axis, m/s")
      ->capture_default_str()
      ->check(CLI::Range(0.0, sim::kMaxPerceptionNoise));
  app.add_option("--miss-prob", m.miss_probability, "perception: a person is lost with it, per period")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--miss-periods", m.miss_periods, "perception: periods a lost person stays lost")
      ->capture_default_str()
      ->check(CLI::Range(1, sim::kMaxMissPeriods));
  app.add_option("--latency", m.latency, "perception: the observation is of t - latency, s (whole periods)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, sim::kMaxPerceptionLatency));
  app.add_option("--occlusion", o.occlusion, "perception: who hides people: none, people, walls, all")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "people", "walls", "all"}));
  app.add_option("--occlusion-rays", m.occlusion_rays, "perception: lines of sight per person (1: its centre)")
      ->capture_default_str()
      ->check(CLI::Range(1, sim::kMaxOcclusionRays));
  app.add_option("--occlusion-fraction", m.occlusion_fraction,
                 "perception: share of blocked lines of sight that hides a person, (0, 1]")
      ->capture_default_str()
      ->check(CLI::Range(std::nextafter(0.0, 1.0), 1.0));
}
// ---- end perception ----

// Crowd models (docs/crowds.md): how the people move, groups, standing people.
void add_crowd_model_options(CLI::App& app, Options& o) {
  sim::EvalParams& p = o.params;
  app.add_option("--crowd-model", o.crowd_model, "how people move: inattentive | social_force | orca")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& v) {
            return sim::parse_crowd_model(v) ? std::string()
                                             : "expects inattentive, social_force or orca, got '" + v + "'";
          },
          "MODEL"));
  app.add_option("--group-sizes", p.crowd_mix.group_size_weights,
                 "weights of walking units of 1, 2, 3, ... people (e.g. 6 3 1)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--group-spacing", p.crowd_mix.group_spacing, "m between neighbours of a group")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--standing-fraction", p.crowd_mix.standing_fraction, "share of units standing still")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--orca-horizon", p.crowd_model.orca.time_horizon, "ORCA time horizon, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--sf-anisotropy", p.crowd_model.social_force.anisotropy,
                 "social force: weight lambda of a repulsion from behind")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
}

Commands add_options(CLI::App& app, Options& o) {
  sim::EvalParams& p = o.params;
  app.add_option("--strategy", p.strategy, "safe navigation strategy (default: the configuration's)");
  app.add_option("--crowds", p.crowds, "number of crowds N")->capture_default_str()->check(CLI::Range(1, kMaxCrowds));
  app.add_option("--seed", p.seed, "base seed S (crowd i: derived from S and i)")
      ->capture_default_str()
      ->check(CLI::Validator(seed_error, "UINT64"));
  app.add_option("--persons", p.persons, "people per crowd M")->capture_default_str();
  app.add_option("--crowd-speed", p.crowd_speed, "crowd speed V along -x, m/s")->capture_default_str();
  app.add_option("--lateral-std", p.lateral_std, "standard deviation of the people's speeds along y, m/s")
      ->capture_default_str()
      ->check(CLI::Range(0.0, kMaxLateralStd));
  app.add_option("--horizon", p.horizon, "horizon H, s (N = round(H / tau))")->capture_default_str();
  app.add_option("--fov", p.fov, "field of view D_fov, m")->capture_default_str();
  app.add_option("--dp", p.position_uncertainty, "position uncertainty D_p, m")->capture_default_str();
  app.add_option("--dv", p.velocity_uncertainty, "velocity uncertainty D_v, m/s")->capture_default_str();
  app.add_option("--duration", p.duration, "run duration, s")->capture_default_str();
  app.add_option("--ref-speed", p.reference_speed, "reference velocity along +x, m/s")->capture_default_str();
  app.add_option("--jobs,-j", o.jobs, "worker threads (results do not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxJobs));
  app.add_option("--out", o.out, "output folder")->capture_default_str();
  app.add_flag("--no-continuation", o.no_continuation,
               "the planner computes no stopping continuations (a run follows one only after a "
               "PLAN_SOLVER_FAILURE without samples; a fifth to a third less planner work)");
  app.add_option("--shard", o.shard, "I/K: run the crowds with index % K == I")
      ->check(CLI::Validator([](const std::string& v) { return shard_error(v); }, "I/K"));
  app.add_option("--config", p.config_file, "planner configuration (YAML)")->capture_default_str();
  app.add_option("--map", p.map, "static obstacles of every run: OctoMap name or path (e.g. corridor)");
  add_sensor_options(app, o);
  app.add_option("--replay", o.replay_dir, "replay one run of this evaluation folder");
  app.add_option("--crowd", o.replay_crowd, "--replay: crowd index");
  app.add_option("--log", o.log_file, "--replay: run log to write (JSON Lines)");
  add_crowd_model_options(app, o);
  auto* merge = app.add_subcommand("merge", "combine shard folders into one evaluation folder");
  merge->add_option("--out", o.merge_out, "merged output folder")->required();
  merge->add_option("shards", o.shard_dirs, "shard folders")->required();
  auto* pool = app.add_subcommand("pool", "one summary.json of evaluation folders that differ only in their seed");
  pool->add_option("--out", o.pool_out, "pooled output folder")->required();
  pool->add_option("folders", o.pool_dirs, "evaluation folders")->required();
  auto* compare = app.add_subcommand("compare", "paired comparison of two strategies on the same crowds");
  compare->add_option("--out", o.compare_out, "JSON file to write (default: standard output only)");
  compare->add_option("--a", o.compare_a, "evaluation folders of strategy a")->required();
  compare->add_option("--b", o.compare_b, "evaluation folders of strategy b (the same crowds, in order)")->required();
  return {merge, pool, compare};
}

int pool(const Options& o) {
  sim::pool_outputs(o.pool_out, o.pool_dirs);
  std::ifstream in(o.pool_out + "/summary.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  print_summary(text, o.pool_out, "summary.json");
  return 0;
}

int compare(const Options& o) {
  const std::string text = sim::compare_outputs_json(o.compare_a, o.compare_b);
  if (!o.compare_out.empty()) {
    std::ofstream out(o.compare_out);
    out << text;
    if (!out) throw sim::EvalError(o.compare_out + ": cannot write");
  }
  std::cout << text;
  return 0;
}

int merge(const Options& o) {
  sim::merge_outputs(o.merge_out, o.shard_dirs);
  std::ifstream in(o.merge_out + "/summary.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  print_summary(text, o.merge_out);
  return 0;
}

int replay(const Options& o) {
  if (o.replay_crowd < 0 || o.log_file.empty()) throw sim::EvalError("--replay needs --crowd INDEX and --log FILE");
  const sim::EvalParams params = sim::read_params(o.replay_dir);
  const sim::CrowdRecord crowd = sim::read_crowd(o.replay_dir, o.replay_crowd);
  std::ofstream log(o.log_file);
  if (!log) throw sim::EvalError(o.log_file + ": cannot write the log");
  const sim::RunResult r = sim::replay_run(params, crowd, &log);
  if (!params.map.empty()) sim::write_map_sidecar(*sim::eval_map(params, sim::eval_config(params)), o.log_file);
  std::cout << "crowd " << o.replay_crowd << ": " << sim::to_string(r.outcome);
  if (r.failed()) std::cout << " (" << sim::to_string(r.failure) << " at t = " << r.failure_time << " s)";
  std::cout << ", log " << o.log_file << "\n";
  return 0;
}

int evaluate(Options& o) {
  sim::EvalParams& p = o.params;
  if (!o.shard.empty()) (void)shard_error(o.shard, &p.shard_index, &p.shard_count);  // checked by the parser
  p.sensor.occlusion = *sim::occlusion_from(o.occlusion);                             // checked by the parser
  p.crowd_model.kind = *sim::parse_crowd_model(o.crowd_model);  // checked by the parser
  p.stopping_continuation = !o.no_continuation;
  if (!p.map.empty()) {
    try {
      p.map = obstacles::resolve_map_path(p.map);  // stored resolved: --replay works from anywhere
    } catch (const obstacles::MapError& e) {
      throw sim::EvalError(e.what());
    }
  }
  ProgressLine progress;
  std::vector<sim::CrowdRecord> crowds;
  const auto rows = sim::run_evaluation(p, o.jobs, &crowds, std::ref(progress));
  sim::write_outputs(o.out, p, crowds, rows);
  print_summary(sim::summary_json(p, rows), o.out);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"safewalk-eval: the planner against seeded crowds, in process (thesis 8.2)"};
  Options o;
  o.params.config_file = sim::default_config_file();
  const Commands commands = add_options(app, o);
  safewalk::cli::add_version_flag(app, "safewalk-eval");
  if (const auto done = safewalk::cli::parse(app, argc, argv)) return *done;
  try {
    if (*commands.merge) return merge(o);
    if (*commands.pool) return pool(o);
    if (*commands.compare) return compare(o);
    if (!o.replay_dir.empty()) return replay(o);
    if (const std::string why = out_error(o.out); !why.empty()) {
      std::cerr << "safewalk-eval: --out: " << why << "\n";
      return safewalk::cli::kExitUsage;
    }
    return evaluate(o);
  } catch (const std::exception& e) {
    std::cerr << "safewalk-eval: " << e.what() << "\n";
    return 1;
  }
}
