#include "safewalk/sim/evaluation.hpp"

#include "safewalk/paths/data_dir.hpp"

#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/stats.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <functional>
#include <mutex>
#include <thread>

namespace safewalk::sim {

namespace {

namespace fs = std::filesystem;

// The area of section 8.2's crowds: 10 x 8 m ahead of the robot standing at the origin.
constexpr double kCrowdAreaMinX = 2.0, kCrowdAreaMinY = -4.0;  // m
constexpr double kCrowdAreaMaxX = 12.0, kCrowdAreaMaxY = 4.0;  // m

}  // namespace

std::string default_config_file() {
  const fs::path path = paths::server_config_file();
  return fs::exists(path) ? path.string() : std::string();
}

planner::PlannerConfig eval_config(const EvalParams& p) {
  planner::PlannerConfig config =
      p.config_file.empty() ? planner::PlannerConfig{} : planner::load_config(p.config_file);
  if (!p.strategy.empty()) config.strategy = planner::parse_strategy(p.strategy);
  if (!(p.horizon > 0.0)) throw EvalError("--horizon must be > 0 s, got " + std::to_string(p.horizon));
  config.mpc.horizon_samples = static_cast<int>(std::lround(p.horizon / config.mpc.tau));
  config.crowd.fov = p.fov;
  config.crowd.position_uncertainty = p.position_uncertainty;
  config.crowd.velocity_uncertainty = p.velocity_uncertainty;
  config.stopping_continuation = p.stopping_continuation;
  if (const std::string problem = config.validate(); !problem.empty())
    throw EvalError("evaluation configuration: " + problem);
  if (p.crowds < 0) throw EvalError("--crowds must be >= 0, got " + std::to_string(p.crowds));
  if (p.persons < 0) throw EvalError("--persons must be >= 0, got " + std::to_string(p.persons));
  if (const std::string problem = validate(p.crowd_model); !problem.empty())
    throw EvalError("crowd model: " + problem);
  if (!(p.duration > 0.0)) throw EvalError("--duration must be > 0 s");
  if (const std::string why = sensor_model_error(p.sensor); !why.empty())
    throw EvalError("evaluation sensor model: " + why);
  if (p.shard_count < 1 || p.shard_index < 0 || p.shard_index >= p.shard_count)
    throw EvalError("--shard I/K needs 0 <= I < K, got " + std::to_string(p.shard_index) + "/" +
                    std::to_string(p.shard_count));
  return config;
}

CrowdRecord make_crowd(const EvalParams& p, int index) {
  CrowdGeneratorParams g;
  g.persons = p.persons;
  g.speed = p.crowd_speed;
  g.lateral_std = p.lateral_std;
  g.area = {kCrowdAreaMinX, kCrowdAreaMinY, kCrowdAreaMaxX, kCrowdAreaMaxY};
  g.seed = derive_seed(p.seed, static_cast<std::uint64_t>(index));
  g.robot_position = Vec2::Zero();
  g.mix = p.crowd_mix;
  CrowdRecord c;
  c.index = index;
  c.seed = g.seed;
  c.people = generate_crowd(g, 1, &c.groups);
  if (std::all_of(c.groups.begin(), c.groups.end(), [](std::uint32_t group) { return group == 0; }))
    c.groups.clear();  // everybody alone: nothing to record
  return c;
}

std::shared_ptr<const obstacles::ObstacleMap> eval_map(const EvalParams& p,
                                                       const planner::PlannerConfig& config) {
  if (p.map.empty()) return nullptr;
  obstacles::MapOptions options;
  options.body_height = config.robot.body_height;
  try {
    return obstacles::load_map(obstacles::resolve_map_path(p.map), options);
  } catch (const obstacles::MapError& e) {
    throw EvalError(e.what());
  } catch (const std::invalid_argument& e) {
    throw EvalError("map '" + p.map + "': " + e.what());
  }
}

Scenario eval_scenario(const EvalParams& p, const CrowdRecord& crowd) {
  Scenario s = make_walk_scenario(Vec2(p.reference_speed, 0.0), p.duration);
  s.name = "eval_crowd_" + std::to_string(crowd.index);
  s.seed = crowd.seed;
  s.people = crowd.people;
  s.people_groups = crowd.groups;
  s.crowd_model = p.crowd_model;
  s.perception.range = p.perception_range;
  s.perception.sensor = p.sensor;
  s.map = p.map;
  // Observations give no uncertainty: the configured D_p, D_v are used.
  s.perception.position_uncertainty = -1.0;
  s.perception.velocity_uncertainty = -1.0;
  return s;
}

namespace {

// The run of one crowd, the same in the batch and in a replay. A fresh Planner
// per run, not one reset() per thread: reset() keeps the planner's
// person-slot layout of earlier runs, which changes the numerics (runs would
// then depend on which crowds a thread ran before).
RunResult run_crowd_once(const EvalParams& params, const planner::PlannerConfig& config,
                         const std::shared_ptr<const obstacles::ObstacleMap>& map, const CrowdRecord& crowd,
                         RunLogWriter* log) {
  planner::Planner planner(config, map);
  InProcessDriver driver(planner);
  WorldOptions options;
  options.strategy = planner::to_string(config.strategy);
  World world(eval_scenario(params, crowd), config, options, map);
  return world.run(driver, log);
}

// Without the stopping continuations (--no-continuation) a run is the full
// planner's as long as every period follows its own fresh plan: in process a
// continuation is followed only after a period whose plan has no samples (a
// solver failure), which makes that period stale. A run with a stale period
// is run again with the continuations, so the flag changes the solver's work
// and never an outcome. With a run log the first run is not logged.
RunResult run_crowd(const EvalParams& params, const planner::PlannerConfig& config,
                    const std::shared_ptr<const obstacles::ObstacleMap>& map, const CrowdRecord& crowd,
                    RunLogWriter* log) {
  if (config.stopping_continuation) return run_crowd_once(params, config, map, crowd, log);
  RunResult without = run_crowd_once(params, config, map, crowd, nullptr);
  if (without.plans_stale == 0 && log == nullptr) return without;
  planner::PlannerConfig again = config;
  again.stopping_continuation = without.plans_stale > 0;
  return run_crowd_once(params, again, map, crowd, log);
}

// Calls run(j) for j in [0, count) on `jobs` threads (this one included);
// rethrows the first exception after every thread has stopped.
void for_each_parallel(std::size_t count, int jobs, const std::function<void(std::size_t)>& run) {
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto worker = [&]() {
    try {
      for (std::size_t j = next++; j < count; j = next++) run(j);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      next = count;
    }
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(count)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

std::vector<RunRow> run_evaluation(const EvalParams& params, int jobs,
                                   std::vector<CrowdRecord>* crowds_out,
                                   const EvalProgress& progress) {
  const planner::PlannerConfig config = eval_config(params);
  const auto map = eval_map(params, config);  // one immutable map shared by every run
  std::vector<CrowdRecord> crowds;
  for (int i = params.shard_index; i < params.crowds; i += params.shard_count)
    crowds.push_back(make_crowd(params, i));
  std::vector<RunRow> rows(crowds.size());
  std::mutex mutex;
  std::size_t done = 0, failures = 0;
  for_each_parallel(crowds.size(), jobs, [&](std::size_t j) {
    rows[j].index = crowds[j].index;
    rows[j].seed = crowds[j].seed;
    rows[j].result = run_crowd(params, config, map, crowds[j], nullptr);
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (rows[j].result.failed()) ++failures;
    if (progress) progress(done, crowds.size(), failures);
  });
  if (crowds_out) *crowds_out = std::move(crowds);
  return rows;
}

RunResult replay_run(const EvalParams& params, const CrowdRecord& crowd, std::ostream* log) {
  const planner::PlannerConfig config = eval_config(params);
  const auto map = eval_map(params, config);
  if (log == nullptr) return run_crowd(params, config, map, crowd, nullptr);
  RunLogWriter writer(*log);
  return run_crowd(params, config, map, crowd, &writer);
}

namespace {

constexpr std::uint64_t kBootstrapSeed = 0x5afe3a1c;  // base seed of the summary's bootstrap intervals

// Wilson intervals of the rates, bootstrap intervals of the medians (one
// seed per figure, from its position in this list).
void add_intervals(EvalSummary& s, const std::vector<std::pair<const char*, std::vector<double>>>& medians) {
  auto rate = [&](const char* name, std::size_t k, std::size_t n) {
    if (const auto i = wilson_interval(k, n)) s.ci95[name] = *i;
  };
  rate("failure_rate", s.failures, s.runs);
  rate("collision_rate", s.collisions, s.runs);
  rate("false_alarm_run_rate", s.false_alarm_runs, s.runs);
  rate("backward_rate", s.backward_runs, s.progress_runs);
  rate("goal_reached_rate", s.goals_reached, s.position_goal_runs);
  for (std::size_t m = 0; m < medians.size(); ++m)
    if (const auto i = bootstrap_median_interval(medians[m].second, derive_seed(kBootstrapSeed, m)))
      s.ci95[medians[m].first] = *i;
}

// The nonlinear MPC's figures of one run into the summary.
void add_sqp(EvalSummary& s, const RunResult& r, std::vector<double>& factorizations) {
  s.sqp_iterations_max = std::max(s.sqp_iterations_max, r.sqp_iterations_max);
  s.sqp_first_feasible_max = std::max(s.sqp_first_feasible_max, r.sqp_first_feasible_max);
  s.sqp_relaxed += r.sqp_relaxed;
  if (r.sqp_factorizations_p50) factorizations.push_back(*r.sqp_factorizations_p50);
  if (r.plan_tau_min) s.plan_tau_min = std::min(s.plan_tau_min.value_or(*r.plan_tau_min), *r.plan_tau_min);
  if (r.plan_tau_max) s.plan_tau_max = std::max(s.plan_tau_max.value_or(*r.plan_tau_max), *r.plan_tau_max);
}

}  // namespace

EvalSummary summarize(const std::vector<RunRow>& rows) {
  EvalSummary s;
  std::vector<double> anticipation, robot_v, person_v, speeds;
  std::vector<double> progress, time_to_goal, clearance, comfort, path, jerk, run_solve;
  std::vector<double> sqp_factorizations;
  for (const auto& row : rows) {
    const RunResult& r = row.result;
    if (r.progress) {
      ++s.progress_runs;
      if (*r.progress < 0.0) ++s.backward_runs;
      progress.push_back(*r.progress);
    }
    if (r.position_goal) ++s.position_goal_runs;
    if (r.goal_reached()) {
      ++s.goals_reached;
      time_to_goal.push_back(r.goal_reached_time);
    }
    if (r.min_person_clearance) clearance.push_back(*r.min_person_clearance);
    comfort.push_back(r.comfort_time);
    path.push_back(r.distance);
    jerk.push_back(r.jerk_squared_integral);
    if (const auto p50 = median(r.solve_ms)) run_solve.push_back(*p50);
    s.states_sent += r.states_sent;
    s.plans_received += r.plans_received;
    s.solve_ms.insert(s.solve_ms.end(), r.solve_ms.begin(), r.solve_ms.end());
    s.solves_max = std::max(s.solves_max, r.solves_max);
    s.iterations_max = std::max(s.iterations_max, r.iterations_max);
    s.changes_max = std::max(s.changes_max, r.changes_max);
    s.perception.add(r.perception);
    add_sqp(s, r, sqp_factorizations);
    if (r.mean_speed_after_3s) speeds.push_back(*r.mean_speed_after_3s);
    if (r.failed()) {
      ++s.failures;
      ++s.failure_kinds[r.failure];
      anticipation.push_back(*r.anticipation_time());
      if (r.first_alarm_time >= 0.0 && r.first_alarm_time <= r.failure_time) ++s.anticipated_failures;
    }
    if (r.collision) {
      ++s.collisions;
      robot_v.push_back(r.collision->contact.robot_velocity);
      person_v.push_back(r.collision->contact.person_velocity);
    }
    if (r.false_alarm()) {
      ++s.false_alarm_runs;
      s.false_alarms += r.alarms;
    }
  }
  s.runs = rows.size();
  if (!rows.empty()) {
    const double n = static_cast<double>(rows.size());
    s.failure_rate = static_cast<double>(s.failures) / n;
    s.collision_rate = static_cast<double>(s.collisions) / n;
  }
  s.median_anticipation_time = median(anticipation);
  s.median_robot_collision_velocity = median(robot_v);
  s.median_person_collision_velocity = median(person_v);
  s.median_mean_speed_after_3s = median(speeds);
  if (!rows.empty()) s.false_alarm_run_rate = static_cast<double>(s.false_alarm_runs) / static_cast<double>(s.runs);
  if (s.progress_runs > 0)
    s.backward_rate = static_cast<double>(s.backward_runs) / static_cast<double>(s.progress_runs);
  if (s.position_goal_runs > 0)
    s.goal_reached_rate = static_cast<double>(s.goals_reached) / static_cast<double>(s.position_goal_runs);
  s.median_progress = median(progress);
  s.median_time_to_goal = median(time_to_goal);
  s.median_min_person_clearance = median(clearance);
  s.median_comfort_time = median(comfort);
  s.median_path_length = median(path);
  s.median_jerk_squared_integral = median(jerk);
  s.median_run_solve_ms_p50 = median(run_solve);
  s.median_sqp_factorizations_p50 = median(sqp_factorizations);
  add_intervals(s, {{"median_anticipation_time", anticipation},
                    {"median_robot_collision_velocity", robot_v},
                    {"median_person_collision_velocity", person_v},
                    {"median_mean_speed_after_3s", speeds},
                    {"median_progress", progress},
                    {"median_time_to_goal", time_to_goal},
                    {"median_min_person_clearance", clearance},
                    {"median_comfort_time", comfort},
                    {"median_path_length", path},
                    {"median_jerk_squared_integral", jerk},
                    {"median_run_solve_ms_p50", run_solve}});
  return s;
}

}  // namespace safewalk::sim
