// safewalk::sim — the batch evaluation's output folder (evaluation.hpp runs
// the crowds; this unit writes and reads what they gave):
//   params.json   the parameters (and the configuration file) of the evaluation
//   crowds.jsonl  one line per crowd: {"index","seed","people":[{id,x,y,vx,vy,radius}]}
//   runs.jsonl    one line per run: "index", "seed", "false_alarm" and the run's
//                 result in full (the run log's summary fields plus
//                 solve_ms_per_plan, wait_ms_per_plan, final_com_acc,
//                 final_support, the collision's distance, clearance, normal)
//   runs.csv      one row per crowd: kRunsCsvColumns, cells of the runs.jsonl
//                 line (a nested object's keys joined to its own by '_')
//   summary.json  failure/collision rates, medians, false alarms, solve-time percentiles,
//                 the largest solves per period, iterations and changes of one solve,
//                 "perception": the runs' sensor counts and coverage pooled
// Replay (safewalk-eval --replay) and merge read the folders written here.
#pragma once

#include "safewalk/sim/evaluation.hpp"

#include <array>
#include <string>
#include <vector>

namespace safewalk::sim {

/// Columns of runs.csv, in order. An empty cell is a null (no failure time,
/// no collision, no solve time) or the failure of a run that did not fail.
inline constexpr std::array<const char*, 42> kRunsCsvColumns = {
    "index", "seed", "outcome", "failure", "failure_time", "first_alarm_time", "anticipation_time",
    "collision_person_id", "collision_robot_velocity", "collision_person_velocity", "false_alarm", "alarms",
    "states_sent", "plans_received", "distance", "mean_speed_after_3s",
    // progress and comfort (progress_metrics.hpp)
    "progress", "goal_reached", "goal_reached_time", "min_person_clearance", "comfort_time",
    "jerk_squared_integral", "solves_max", "iterations_max", "changes_max",
    // the largest sums over one period's solves
    "period_iterations_max", "period_changes_max",
    // perception (perception.hpp): coverage of D_p + D_v t, the sensor's counts
    "perception_coverage", "perception_sample_coverage", "perception_max_error", "perception_occluded",
    "perception_missed",
    // the wall-clock columns last
    "solve_ms_p50", "solve_ms_p90", "solve_ms_p99", "solve_ms_max",
    // the nonlinear MPC (planner::SqpStats of the fresh plans) and the periods' lengths
    "sqp_iterations_max", "sqp_first_feasible_max", "sqp_relaxed", "sqp_factorizations_p50", "plan_tau_min",
    "plan_tau_max"};

/// Writes params.json, crowds.jsonl, runs.jsonl, runs.csv, summary.json.
void write_outputs(const std::string& dir, const EvalParams& params,
                   const std::vector<CrowdRecord>& crowds, const std::vector<RunRow>& rows);

/// Reads an output folder back (params, crowds, rows); throws EvalError.
EvalParams read_params(const std::string& dir);
std::vector<CrowdRecord> read_crowds(const std::string& dir);
std::vector<RunRow> read_rows(const std::string& dir);
/// Crowd `index` of the folder; throws EvalError when it has none.
CrowdRecord read_crowd(const std::string& dir, int index);

/// Combines shard folders (same parameters but the shard, disjoint indices)
/// into `out` exactly as one unsharded run writes it; throws EvalError when
/// parameters differ, an index repeats or is missing.
void merge_outputs(const std::string& out, const std::vector<std::string>& shard_dirs);

/// Pools evaluation folders that differ only in their seed (and crowd
/// count): writes out/summary.json, the summary of all their runs together
/// (params of the first folder, plus "pooled_from": the folders and
/// "seeds": their seeds); throws EvalError when other parameters differ.
void pool_outputs(const std::string& out, const std::vector<std::string>& dirs);

/// The paired comparison of two strategies on the same crowds: folder a[i]
/// against b[i], which must share the crowds (seed, crowds, persons, crowd
/// speed and spread, duration, reference speed, perception range: EvalError
/// otherwise), crowd by crowd over all pairs of folders; failures compared by
/// compare_paired (McNemar's exact test, paired bootstrap of the rate
/// difference a - b). Returns the JSON text (docs/results.md, metrics).
std::string compare_outputs_json(const std::vector<std::string>& a, const std::vector<std::string>& b);

/// summary.json's content.
std::string summary_json(const EvalParams& params, const std::vector<RunRow>& rows);

/// One line of runs.jsonl and one row of runs.csv (no line end).
std::string run_row_jsonl(const RunRow& row);
std::string run_row_csv(const RunRow& row);
/// A RunRow from its runs.jsonl line; throws EvalError.
RunRow run_row_from_jsonl(const std::string& line);

}  // namespace safewalk::sim
