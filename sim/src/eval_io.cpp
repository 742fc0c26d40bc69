#include "safewalk/sim/eval_io.hpp"

#include "crowd_model_json.hpp"
#include "result_json.hpp"

#include "safewalk/sim/stats.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace safewalk::sim {

namespace {

using json_io::json;
using json_io::nullable;
namespace fs = std::filesystem;

json params_json(const EvalParams& p) {
  return {{"strategy", p.strategy},
          {"crowds", p.crowds},
          {"seed", p.seed},
          {"persons", p.persons},
          {"crowd_speed", p.crowd_speed},
          {"lateral_std", p.lateral_std},
          {"horizon", p.horizon},
          {"fov", p.fov},
          {"position_uncertainty", p.position_uncertainty},
          {"velocity_uncertainty", p.velocity_uncertainty},
          {"duration", p.duration},
          {"reference_speed", p.reference_speed},
          {"perception_range", p.perception_range},
          {"shard_index", p.shard_index},
          {"shard_count", p.shard_count},
          {"config_file", p.config_file},
          {"map", p.map},
          {"sensor", json_io::sensor_json(p.sensor)},
          {"crowd_model", json_io::crowd_model_json(p.crowd_model)},
          {"crowd_mix", json_io::crowd_mix_json(p.crowd_mix)},
          {"stopping_continuation", p.stopping_continuation}};
}

EvalParams params_from_json(const json& j) {
  EvalParams p;
  p.strategy = j.at("strategy").get<std::string>();
  p.crowds = j.at("crowds").get<int>();
  p.seed = j.at("seed").get<std::uint64_t>();
  p.persons = j.at("persons").get<int>();
  p.crowd_speed = j.at("crowd_speed").get<double>();
  p.lateral_std = j.at("lateral_std").get<double>();
  p.horizon = j.at("horizon").get<double>();
  p.fov = j.at("fov").get<double>();
  p.position_uncertainty = j.at("position_uncertainty").get<double>();
  p.velocity_uncertainty = j.at("velocity_uncertainty").get<double>();
  p.duration = j.at("duration").get<double>();
  p.reference_speed = j.at("reference_speed").get<double>();
  p.perception_range = j.at("perception_range").get<double>();
  p.shard_index = j.at("shard_index").get<int>();
  p.shard_count = j.at("shard_count").get<int>();
  p.config_file = j.at("config_file").get<std::string>();
  p.map = j.value("map", std::string());  // optional: no key, no map
  if (j.contains("sensor")) {  // optional: no key, a perfect sensor
    try {
      p.sensor = json_io::sensor_from(j.at("sensor"));
    } catch (const std::invalid_argument& e) {
      throw EvalError(std::string("params.json: sensor: ") + e.what());
    }
  }
  // optional: no key, the inattentive crowd of people alone
  if (j.contains("crowd_model")) p.crowd_model = json_io::crowd_model_from(j.at("crowd_model"));
  if (j.contains("crowd_mix")) p.crowd_mix = json_io::crowd_mix_from(j.at("crowd_mix"));
  p.stopping_continuation = j.value("stopping_continuation", true);  // optional: no key, continuations
  return p;
}

json crowd_json(const CrowdRecord& c) {
  json people = json::array();
  for (const auto& p : c.people) people.push_back(json_io::person_json(p));
  json j = {{"index", c.index}, {"seed", c.seed}, {"people", people}};
  if (!c.groups.empty()) j["groups"] = c.groups;  // written only when someone walks in a group
  return j;
}

CrowdRecord crowd_from_json(const json& j) {
  CrowdRecord c;
  c.index = j.at("index").get<int>();
  c.seed = j.at("seed").get<std::uint64_t>();
  for (const auto& p : j.at("people")) c.people.push_back(json_io::person_from(p));
  if (j.contains("groups")) c.groups = j.at("groups").get<std::vector<std::uint32_t>>();
  return c;
}

json row_json(const RunRow& row) {
  json j = json_io::run_result_json(row.result, json_io::ResultDetail::Full);
  j["index"] = row.index;
  j["seed"] = row.seed;
  j["false_alarm"] = row.result.false_alarm() ? 1 : 0;
  return j;
}

RunRow row_from_json(const json& j) {
  RunRow row;
  row.index = j.at("index").get<int>();
  row.seed = j.at("seed").get<std::uint64_t>();
  row.result = json_io::run_result_from_json(j);
  return row;
}

// The cells of a row's JSON: numbers in shortest round-trip text, strings as
// they are, null empty; a nested object's keys joined to its own by '_'.
void csv_cells(const json& j, const std::string& prefix, std::map<std::string, std::string>& cells) {
  for (const auto& [key, value] : j.items()) {
    const std::string name = prefix.empty() ? key : prefix + "_" + key;
    if (value.is_object())
      csv_cells(value, name, cells);
    else
      cells[name] = value.is_null() ? std::string() : value.is_string() ? value.get<std::string>() : value.dump();
  }
}

std::vector<json> read_jsonl(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw EvalError(file.string() + ": cannot open");
  std::vector<json> lines;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    try {
      lines.push_back(json::parse(line));
    } catch (const json::exception& e) {
      throw EvalError(file.string() + ":" + std::to_string(n) + ": not JSON: " + e.what());
    }
  }
  return lines;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  if (!out) throw EvalError(file.string() + ": cannot write");
}

}  // namespace

std::string run_row_jsonl(const RunRow& row) { return row_json(row).dump(); }

std::string run_row_csv(const RunRow& row) {
  std::map<std::string, std::string> cells;
  csv_cells(row_json(row), "", cells);
  if (!row.result.failed()) cells["failure"].clear();
  std::string line;
  for (const char* column : kRunsCsvColumns) {
    if (!line.empty()) line += ',';
    line += cells[column];
  }
  return line;
}

RunRow run_row_from_jsonl(const std::string& line) {
  try {
    return row_from_json(json::parse(line));
  } catch (const json::exception& e) {
    throw EvalError(std::string("a runs.jsonl line: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw EvalError(std::string("a runs.jsonl line: ") + e.what());
  }
}

std::string summary_json(const EvalParams& params, const std::vector<RunRow>& rows) {
  const EvalSummary figures = summarize(rows);
  json kinds = json::object();
  for (const auto& [kind, count] : figures.failure_kinds) kinds[to_string(kind)] = count;
  EvalParams unsharded = params;
  unsharded.shard_index = 0;
  unsharded.shard_count = 1;
  json s = {{"params", params_json(unsharded)},
            {"runs", figures.runs},
            {"failures", figures.failures},
            {"failure_rate", nullable(figures.failure_rate)},
            {"collisions", figures.collisions},
            {"collision_rate", nullable(figures.collision_rate)},
            {"failure_kinds", kinds},
            {"anticipated_failures", figures.anticipated_failures},
            {"median_anticipation_time", nullable(figures.median_anticipation_time)},
            {"median_robot_collision_velocity", nullable(figures.median_robot_collision_velocity)},
            {"median_person_collision_velocity", nullable(figures.median_person_collision_velocity)},
            {"false_alarms", figures.false_alarms},
            {"false_alarm_runs", figures.false_alarm_runs},
            {"median_mean_speed_after_3s", nullable(figures.median_mean_speed_after_3s)},
            {"states_sent", figures.states_sent},
            {"plans_received", figures.plans_received},
            {"solve_ms", json_io::time_stats_json(figures.solve_ms)},
            {"solves_max", figures.solves_max},
            {"iterations_max", figures.iterations_max},
            {"changes_max", figures.changes_max},
            {"perception", json_io::perception_stats_json(figures.perception)},
            {"false_alarm_run_rate", nullable(figures.false_alarm_run_rate)},
            {"progress_runs", figures.progress_runs},
            {"backward_runs", figures.backward_runs},
            {"backward_rate", nullable(figures.backward_rate)},
            {"median_progress", nullable(figures.median_progress)},
            {"position_goal_runs", figures.position_goal_runs},
            {"goals_reached", figures.goals_reached},
            {"goal_reached_rate", nullable(figures.goal_reached_rate)},
            {"median_time_to_goal", nullable(figures.median_time_to_goal)},
            {"median_min_person_clearance", nullable(figures.median_min_person_clearance)},
            {"median_comfort_time", nullable(figures.median_comfort_time)},
            {"median_path_length", nullable(figures.median_path_length)},
            {"median_jerk_squared_integral", nullable(figures.median_jerk_squared_integral)},
            {"median_run_solve_ms_p50", nullable(figures.median_run_solve_ms_p50)},
            // the nonlinear MPC and the periods' lengths over the runs
            {"sqp_iterations_max", figures.sqp_iterations_max},
            {"sqp_first_feasible_max", figures.sqp_first_feasible_max},
            {"sqp_relaxed", figures.sqp_relaxed},
            {"median_sqp_factorizations_p50", nullable(figures.median_sqp_factorizations_p50)},
            {"plan_tau_min", nullable(figures.plan_tau_min)},
            {"plan_tau_max", nullable(figures.plan_tau_max)}};
  json ci = json::object();
  for (const auto& [name, interval] : figures.ci95) ci[name] = json::array({interval.low, interval.high});
  s["ci95"] = ci;
  return s.dump(2) + "\n";
}

void write_outputs(const std::string& dir, const EvalParams& params,
                   const std::vector<CrowdRecord>& crowds, const std::vector<RunRow>& rows) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw EvalError(dir + ": cannot create the output folder: " + ec.message());
  const fs::path d(dir);
  write_text(d / "params.json", params_json(params).dump(2) + "\n");
  std::ostringstream crowds_text, rows_text, csv;
  for (const auto& c : crowds) crowds_text << crowd_json(c).dump() << '\n';
  for (std::size_t c = 0; c < kRunsCsvColumns.size(); ++c) csv << (c ? "," : "") << kRunsCsvColumns[c];
  csv << '\n';
  for (const auto& row : rows) {
    rows_text << run_row_jsonl(row) << '\n';
    csv << run_row_csv(row) << '\n';
  }
  write_text(d / "crowds.jsonl", crowds_text.str());
  write_text(d / "runs.jsonl", rows_text.str());
  write_text(d / "runs.csv", csv.str());
  write_text(d / "summary.json", summary_json(params, rows));
}

EvalParams read_params(const std::string& dir) {
  const fs::path file = fs::path(dir) / "params.json";
  std::ifstream in(file);
  if (!in) throw EvalError(file.string() + ": cannot open (not an evaluation folder?)");
  try {
    return params_from_json(json::parse(in));
  } catch (const json::exception& e) {
    throw EvalError(file.string() + ": " + e.what());
  }
}

std::vector<CrowdRecord> read_crowds(const std::string& dir) {
  std::vector<CrowdRecord> crowds;
  try {
    for (const auto& j : read_jsonl(fs::path(dir) / "crowds.jsonl")) crowds.push_back(crowd_from_json(j));
  } catch (const json::exception& e) {
    throw EvalError(dir + "/crowds.jsonl: " + e.what());
  }
  return crowds;
}

CrowdRecord read_crowd(const std::string& dir, int index) {
  for (auto& c : read_crowds(dir))
    if (c.index == index) return c;
  throw EvalError(dir + "/crowds.jsonl has no crowd " + std::to_string(index));
}

std::vector<RunRow> read_rows(const std::string& dir) {
  std::vector<RunRow> rows;
  try {
    for (const auto& j : read_jsonl(fs::path(dir) / "runs.jsonl")) rows.push_back(row_from_json(j));
  } catch (const json::exception& e) {
    throw EvalError(dir + "/runs.jsonl: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw EvalError(dir + "/runs.jsonl: " + e.what());
  }
  return rows;
}

void merge_outputs(const std::string& out, const std::vector<std::string>& shard_dirs) {
  if (shard_dirs.empty()) throw EvalError("merge: no shard folder given");
  EvalParams merged;
  json reference;
  std::map<int, CrowdRecord> crowds;
  std::map<int, RunRow> rows;
  for (std::size_t s = 0; s < shard_dirs.size(); ++s) {
    EvalParams p = read_params(shard_dirs[s]);
    json key = params_json(p);
    key.erase("shard_index");
    key.erase("shard_count");
    if (s == 0) {
      merged = p;
      reference = key;
    } else if (key != reference) {
      throw EvalError("merge: " + shard_dirs[s] + " was run with other parameters than " +
                      shard_dirs[0] + " (" + key.dump() + " vs " + reference.dump() + ")");
    }
    for (auto& c : read_crowds(shard_dirs[s]))
      if (!crowds.emplace(c.index, c).second)
        throw EvalError("merge: crowd " + std::to_string(c.index) + " appears in two shards");
    for (auto& r : read_rows(shard_dirs[s]))
      if (!rows.emplace(r.index, r).second)
        throw EvalError("merge: run " + std::to_string(r.index) + " appears in two shards");
  }
  for (int i = 0; i < merged.crowds; ++i)
    if (!rows.count(i) || !crowds.count(i))
      throw EvalError("merge: run " + std::to_string(i) + " of " + std::to_string(merged.crowds) +
                      " is in none of the shards");
  merged.shard_index = 0;
  merged.shard_count = 1;
  std::vector<CrowdRecord> crowd_list;
  std::vector<RunRow> row_list;
  for (auto& [i, c] : crowds) crowd_list.push_back(c);
  for (auto& [i, r] : rows) row_list.push_back(r);
  write_outputs(out, merged, crowd_list, row_list);
}

}  // namespace safewalk::sim
