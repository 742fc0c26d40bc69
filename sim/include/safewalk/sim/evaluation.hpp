// safewalk::sim — the batch evaluation of section 8.2: one configuration of
// the controller against N seeded crowds, in process (no DDS).
//
// Crowd i has seed derive_seed(seed, i): results do not depend on the number
// of worker threads nor on sharding. This unit runs crowds and returns their
// rows in memory; eval_io.hpp writes and reads the output folder.
#pragma once

#include "safewalk/planner/config.hpp"
#include "safewalk/sim/intervals.hpp"
#include "safewalk/sim/scenario.hpp"
#include "safewalk/sim/world.hpp"

#include <cstdint>
#include <exception>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace safewalk::sim {

/// Bad evaluation parameters or output folders; the message says which.
class EvalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EvalParams {
  std::string strategy;           ///< "" = the configuration's
  int crowds = 100;               ///< N
  std::uint64_t seed = 1;         ///< S
  int persons = 16;               ///< M
  double crowd_speed = 0.5;       ///< V (m/s, along -x)
  double lateral_std = 0.2;       ///< speeds along y ~ N(0, lateral_std^2) (m/s)
  double horizon = 1.8;           ///< H (s): mpc.horizon_samples = round(H / tau)
  double fov = 4.0;               ///< D_fov (m)
  double position_uncertainty = 0.0;  ///< D_p (m), configured; observations give -1
  double velocity_uncertainty = 0.0;  ///< D_v (m/s)
  double duration = 20.0;         ///< s
  double reference_speed = 0.5;   ///< velocity goal along +x (m/s), table 8.2
  double perception_range = 10.0; ///< m; the planner applies D_fov on top
  int shard_index = 0;            ///< runs crowds with index % shard_count == shard_index
  int shard_count = 1;
  std::string config_file;        ///< "" = built-in defaults
  /// Static obstacles of every run: an OctoMap name or path
  /// (obstacles::resolve_map_path from the current directory; safewalk-eval
  /// stores the resolved path); "" = none. The planner gets the same map.
  std::string map;
  /// The sensor of every run (perception.hpp; the defaults: perfect
  /// perception within perception_range). Its random draws are seeded with
  /// each crowd's seed, apart from the crowd's own draws.
  SensorModel sensor;
  /// How the people move and the crowd's groups and standing people
  /// (--crowd-model, --group-sizes, --group-spacing, --standing-fraction,
  /// --orca-horizon, --sf-relaxation); the defaults are the thesis's crowd.
  CrowdModelParams crowd_model;
  CrowdMixParams crowd_mix;
  /// The planner's stopping continuations (PlannerConfig::stopping_continuation).
  /// A run follows one only after a PLAN_SOLVER_FAILURE without samples;
  /// false (--no-continuation) skips their solves, a third of a crowd
  /// period's work (docs/performance.md, "Evaluations").
  bool stopping_continuation = true;
};

/// The configuration file used when none is given: the source tree's
/// The data directory's server.yaml (safewalk::paths: installed
/// share/safewalk, else the source tree's config/) when it exists, else ""
/// (built-in defaults).
std::string default_config_file();

/// Configuration of the evaluation: the file (or defaults) with the
/// overrides of `params`; throws planner::ConfigError / EvalError.
planner::PlannerConfig eval_config(const EvalParams& params);

/// The evaluation's map loaded as the planner reads it (body_height of
/// `config`); nullptr when params.map is empty. Throws EvalError with the
/// obstacles::MapError's line.
std::shared_ptr<const obstacles::ObstacleMap> eval_map(const EvalParams& params,
                                                       const planner::PlannerConfig& config);

struct CrowdRecord {
  int index = 0;
  std::uint64_t seed = 0;
  std::vector<Person> people;
  std::vector<std::uint32_t> groups;  ///< per person (0: alone); empty: everybody alone
};

/// Crowd `index`: generator of section 8.2 over x in [2, 12], y in [-4, 4]
/// (the 10 x 8 m area ahead of the standing robot) with seed derive_seed(S, index).
CrowdRecord make_crowd(const EvalParams& params, int index);

/// The run of one crowd: standing start, velocity goal (reference_speed, 0),
/// map = params.map.
Scenario eval_scenario(const EvalParams& params, const CrowdRecord& crowd);

struct RunRow {
  int index = 0;
  std::uint64_t seed = 0;
  RunResult result;
};

/// Progress report: runs done, runs in this shard, failures so far.
using EvalProgress = std::function<void(std::size_t, std::size_t, std::size_t)>;

/// Runs this shard's crowds on `jobs` threads (a fresh Planner for every
/// crowd, so that a run is the same whichever thread runs it and after what).
/// Rows and crowds are returned in index order.
std::vector<RunRow> run_evaluation(const EvalParams& params, int jobs,
                                   std::vector<CrowdRecord>* crowds,
                                   const EvalProgress& progress = {});

/// The figures of section 8.2 over a set of runs (summary.json).
struct EvalSummary {
  std::size_t runs = 0;
  std::size_t failures = 0;                ///< runs that failed (collisions too)
  std::size_t collisions = 0;
  std::map<FailureKind, int> failure_kinds;///< failed runs per kind
  std::size_t anticipated_failures = 0;    ///< failures with an alarm at or before them
  std::optional<double> failure_rate;      ///< failures / runs; nullopt without runs
  std::optional<double> collision_rate;    ///< collisions / runs
  std::optional<double> median_anticipation_time;        ///< s, over the failures
  std::optional<double> median_robot_collision_velocity; ///< m/s, over the collisions
  std::optional<double> median_person_collision_velocity;
  long long false_alarms = 0;              ///< alarms in runs that did not fail
  std::size_t false_alarm_runs = 0;        ///< runs that did not fail but raised alarms
  std::optional<double> median_mean_speed_after_3s;      ///< m/s
  std::uint64_t states_sent = 0;
  std::uint64_t plans_received = 0;
  std::vector<double> solve_ms;            ///< every fresh plan's solve time, run after run
  std::uint32_t solves_max = 0;            ///< the runs' largest RunResult::solves_max
  std::uint32_t iterations_max = 0;        ///< ... iterations_max (of one solve)
  std::uint32_t changes_max = 0;           ///< ... changes_max (of one solve)
  PerceptionStats perception;              ///< the runs' sensor counts and coverage, pooled
  // Progress and comfort (RunResult's progress metrics).
  std::optional<double> false_alarm_run_rate;  ///< false_alarm_runs / runs
  std::size_t progress_runs = 0;           ///< runs with a progress (a goal with a direction)
  std::size_t backward_runs = 0;           ///< ... whose progress < 0
  std::optional<double> backward_rate;     ///< backward_runs / progress_runs
  std::optional<double> median_progress;   ///< m, over progress_runs
  std::size_t position_goal_runs = 0;      ///< runs with a position goal
  std::size_t goals_reached = 0;           ///< ... that reached it
  std::optional<double> goal_reached_rate; ///< goals_reached / position_goal_runs
  std::optional<double> median_time_to_goal;           ///< s, over the goals reached
  std::optional<double> median_min_person_clearance;   ///< m, over runs with people
  std::optional<double> median_comfort_time;           ///< s
  std::optional<double> median_path_length;            ///< m (RunResult::distance)
  std::optional<double> median_jerk_squared_integral;  ///< m^2/s^5
  std::optional<double> median_run_solve_ms_p50;       ///< ms, the runs' median solve times
  // The nonlinear MPC over the runs (RunResult::sqp_*, plan_tau_*).
  std::uint32_t sqp_iterations_max = 0;    ///< most Newton iterations of one plan
  std::int32_t sqp_first_feasible_max = -1;///< latest first feasible iteration (-1: none)
  std::uint64_t sqp_relaxed = 0;           ///< relaxed plans, summed
  std::optional<double> median_sqp_factorizations_p50;  ///< the runs' median factorizations per plan
  std::optional<double> plan_tau_min;      ///< s, the shortest period of any run
  std::optional<double> plan_tau_max;      ///< s, the longest
  /// 95% intervals, keyed by the figure's summary.json name: Wilson for the
  /// rates, percentile bootstrap (kBootstrapResamples, seeded) for the
  /// medians; figures without a value have none.
  std::map<std::string, Interval> ci95;
};
/// The figures of `rows` (the bootstrap seeds are fixed: the same rows give
/// the same intervals).
EvalSummary summarize(const std::vector<RunRow>& rows);

/// One run again, with its full log written to `log` (may be null).
RunResult replay_run(const EvalParams& params, const CrowdRecord& crowd, std::ostream* log);

}  // namespace safewalk::sim
