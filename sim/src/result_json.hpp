// safewalk::sim (private) — JSON of the simulator's values, shared by the run
// log and the evaluator's files, and the one serializer of a RunResult: the
// run log's summary line and the evaluator's rows (runs.jsonl, runs.csv) are
// written from run_result_json.
#pragma once

#include "safewalk/sim/run_result.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace safewalk::sim::json_io {

using nlohmann::json;

json vec(const Vec2& v);                       ///< [x, y]
Vec2 vec_from(const json& j);
json footstep_json(const Footstep& f);         ///< {x, y, theta, side, start_time, duration}
Footstep footstep_from(const json& j);
json person_json(const Person& p);             ///< {id, x, y, vx, vy, radius}
Person person_from(const json& j);
/// The sensor's counts and coverage of a run or of an evaluation (perception.hpp).
json perception_stats_json(const PerceptionStats& s);
PerceptionStats perception_stats_from(const json& j);
/// The sensor model {position_noise, velocity_noise, miss_probability,
/// miss_periods, latency, occlusion, occlusion_rays, occlusion_fraction};
/// sensor_from throws std::invalid_argument on an unknown occlusion.
json sensor_json(const SensorModel& m);
SensorModel sensor_from(const json& j);
json nullable(const std::optional<double>& v); ///< the number or null
std::optional<double> nullable_from(const json& j);
json time_or_null(double t);                   ///< t when t >= 0, else null (a time that did not happen)
double time_or_minus_one(const json& j);
/// {count, mean, p50, p90, p99, max} of time_stats (numbers null when empty).
json time_stats_json(const std::vector<double>& values_ms);

RunResult::Outcome outcome_from(const std::string& name);  ///< inverse of to_string; throws std::invalid_argument
FailureKind failure_from(const std::string& name);         ///< inverse of to_string; throws std::invalid_argument

/// How much of a run its JSON carries.
enum class ResultDetail : std::uint8_t {
  /// The run log's summary line: outcome, failure, times, counts, speeds,
  /// the final CoM, solve/wait time statistics, the collision's person, time
  /// and velocities.
  Summary,
  /// The evaluator's rows: Summary plus every solve and wait time
  /// (solve_ms_per_plan, wait_ms_per_plan), the final CoM acceleration and
  /// support foot, the collision's distance, clearance and normal: all of
  /// RunResult, read back by run_result_from_json.
  Full
};

/// The one serialization of a run's result (keys: docs of the run log and of
/// the evaluator's outputs).
json run_result_json(const RunResult& r, ResultDetail detail);

/// A RunResult from run_result_json(r, ResultDetail::Full); throws
/// nlohmann::json::exception on a missing or mistyped key,
/// std::invalid_argument on an unknown outcome or failure kind.
RunResult run_result_from_json(const json& j);

}  // namespace safewalk::sim::json_io
