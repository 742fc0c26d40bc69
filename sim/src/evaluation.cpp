#include "safewalk/sim/evaluation.hpp"

#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/stats.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

namespace safewalk::sim {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json nullable(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json nullable_time(double t) { return t >= 0.0 ? json(t) : json(nullptr); }
std::optional<double> opt(const json& j) {
  return j.is_null() ? std::nullopt : std::optional<double>(j.get<double>());
}
double time_or_minus_one(const json& j) { return j.is_null() ? -1.0 : j.get<double>(); }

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
          {"map", p.map}};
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
  p.map = j.value("map", std::string());  // folders written before maps have none
  return p;
}

json crowd_json(const CrowdRecord& c) {
  json people = json::array();
  for (const auto& p : c.people)
    people.push_back({{"id", p.id}, {"x", p.position.x()}, {"y", p.position.y()},
                      {"vx", p.velocity.x()}, {"vy", p.velocity.y()}, {"radius", p.radius}});
  return {{"index", c.index}, {"seed", c.seed}, {"people", people}};
}

CrowdRecord crowd_from_json(const json& j) {
  CrowdRecord c;
  c.index = j.at("index").get<int>();
  c.seed = j.at("seed").get<std::uint64_t>();
  for (const auto& p : j.at("people")) {
    Person person;
    person.id = p.at("id").get<std::uint32_t>();
    person.position = Vec2(p.at("x").get<double>(), p.at("y").get<double>());
    person.velocity = Vec2(p.at("vx").get<double>(), p.at("vy").get<double>());
    person.radius = p.at("radius").get<double>();
    c.people.push_back(person);
  }
  return c;
}

json row_json(const RunRow& row) {
  const RunResult& r = row.result;
  json j = {{"index", row.index},
            {"seed", row.seed},
            {"outcome", to_string(r.outcome)},
            {"failure", to_string(r.failure)},
            {"failure_detail", r.failure_detail},
            {"failure_time", nullable_time(r.failure_time)},
            {"end_time", r.end_time},
            {"first_alarm_time", nullable_time(r.first_alarm_time)},
            {"alarms", r.alarms},
            {"goal_reached_time", nullable_time(r.goal_reached_time)},
            {"states_sent", r.states_sent},
            {"plans_received", r.plans_received},
            {"plans_stale", r.plans_stale},
            {"distance", r.distance},
            {"mean_speed_after_3s", nullable(r.mean_speed_after_3s)},
            {"mean_forward_speed_after_3s", nullable(r.mean_forward_speed_after_3s)},
            {"capture_point_in_support", r.capture_point_in_support},
            {"solve_ms", r.solve_ms}};
  if (r.collision) {
    const auto& c = r.collision->contact;
    j["collision"] = {{"person_id", r.collision->person_id}, {"t", r.collision->time},
                      {"distance", c.distance},             {"normal", {c.normal.x(), c.normal.y()}},
                      {"robot_velocity", c.robot_velocity}, {"person_velocity", c.person_velocity}};
  } else {
    j["collision"] = nullptr;
  }
  return j;
}

RunResult::Outcome outcome_from(const std::string& s) {
  if (s == "collision") return RunResult::Outcome::Collision;
  if (s == "failure") return RunResult::Outcome::Failure;
  return RunResult::Outcome::Completed;
}

FailureKind failure_from(const std::string& s) {
  for (auto k : {FailureKind::None, FailureKind::Collision, FailureKind::CopOutsideSupport,
                 FailureKind::ComOutsideRegion, FailureKind::StepPlacement,
                 FailureKind::PlannerSilent, FailureKind::InvalidPlan, FailureKind::ObstacleContact,
                 FailureKind::PlannerWithoutMap})
    if (s == to_string(k)) return k;
  throw EvalError("unknown failure kind '" + s + "'");
}

RunRow row_from_json(const json& j) {
  RunRow row;
  row.index = j.at("index").get<int>();
  row.seed = j.at("seed").get<std::uint64_t>();
  RunResult& r = row.result;
  r.outcome = outcome_from(j.at("outcome").get<std::string>());
  r.failure = failure_from(j.at("failure").get<std::string>());
  r.failure_detail = j.at("failure_detail").get<std::string>();
  r.failure_time = time_or_minus_one(j.at("failure_time"));
  r.end_time = j.at("end_time").get<double>();
  r.first_alarm_time = time_or_minus_one(j.at("first_alarm_time"));
  r.alarms = j.at("alarms").get<int>();
  r.goal_reached_time = time_or_minus_one(j.at("goal_reached_time"));
  r.states_sent = j.at("states_sent").get<std::uint64_t>();
  r.plans_received = j.at("plans_received").get<std::uint64_t>();
  r.plans_stale = j.at("plans_stale").get<std::uint64_t>();
  r.distance = j.at("distance").get<double>();
  r.mean_speed_after_3s = opt(j.at("mean_speed_after_3s"));
  r.mean_forward_speed_after_3s = opt(j.at("mean_forward_speed_after_3s"));
  r.capture_point_in_support = j.at("capture_point_in_support").get<bool>();
  r.solve_ms = j.at("solve_ms").get<std::vector<double>>();
  if (const json& c = j.at("collision"); !c.is_null()) {
    CollisionInfo info;
    info.person_id = c.at("person_id").get<std::uint32_t>();
    info.time = c.at("t").get<double>();
    info.contact.colliding = true;
    info.contact.distance = c.at("distance").get<double>();
    info.contact.normal = Vec2(c.at("normal")[0].get<double>(), c.at("normal")[1].get<double>());
    info.contact.robot_velocity = c.at("robot_velocity").get<double>();
    info.contact.person_velocity = c.at("person_velocity").get<double>();
    r.collision = info;
  }
  return row;
}

// Shortest round-trip text of a number; "" for none.
std::string csv_number(const std::optional<double>& v) { return v ? json(*v).dump() : ""; }
std::string csv_time(double t) { return t >= 0.0 ? json(t).dump() : ""; }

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

bool false_alarm(const RunResult& r) { return !r.failed() && r.alarms > 0; }

}  // namespace

const char* const kRunsCsvColumns =
    "index,seed,outcome,failure_kind,failure_time,first_alarm_time,anticipation_time,"
    "collision_person_id,collision_velocity_robot,collision_velocity_person,false_alarm,alarms,"
    "states_sent,plans_received,distance,mean_speed_after_3s,solve_ms_p50,solve_ms_p90,"
    "solve_ms_p99,solve_ms_max";

std::string default_config_file() {
  const fs::path path = fs::path(SAFEWALK_CONFIG_DIR) / "server.yaml";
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
  if (const std::string problem = config.validate(); !problem.empty())
    throw EvalError("evaluation configuration: " + problem);
  if (p.crowds < 0) throw EvalError("--crowds must be >= 0, got " + std::to_string(p.crowds));
  if (p.persons < 0) throw EvalError("--persons must be >= 0, got " + std::to_string(p.persons));
  if (!(p.duration > 0.0)) throw EvalError("--duration must be > 0 s");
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
  g.area = {2.0, -4.0, 12.0, 4.0};  // 10 x 8 m ahead of the robot standing at the origin
  g.seed = derive_seed(p.seed, static_cast<std::uint64_t>(index));
  g.robot_position = Vec2::Zero();
  CrowdRecord c;
  c.index = index;
  c.seed = g.seed;
  c.people = generate_crowd(g);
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
  s.perception.range = p.perception_range;
  s.map = p.map;
  // Observations give no uncertainty: the configured D_p, D_v are used.
  s.perception.position_uncertainty = -1.0;
  s.perception.velocity_uncertainty = -1.0;
  return s;
}

std::vector<RunRow> run_evaluation(const EvalParams& params, int jobs,
                                   std::vector<CrowdRecord>* crowds_out,
                                   const EvalProgress& progress) {
  const planner::PlannerConfig config = eval_config(params);
  const auto map = eval_map(params, config);  // one immutable map shared by every run
  std::vector<int> indices;
  for (int i = params.shard_index; i < params.crowds; i += params.shard_count) indices.push_back(i);
  std::vector<CrowdRecord> crowds;
  crowds.reserve(indices.size());
  for (int i : indices) crowds.push_back(make_crowd(params, i));
  std::vector<RunRow> rows(indices.size());

  WorldOptions options;
  options.strategy = planner::to_string(config.strategy);
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::size_t done = 0, failures = 0;
  std::exception_ptr error;
  auto worker = [&]() {
    try {
      for (std::size_t j = next++; j < crowds.size(); j = next++) {
        // A fresh Planner per crowd, not one reset() per thread: reset() keeps
        // the planner's person-slot layout of earlier runs, which changes the
        // numerics (runs then depend on which crowds a thread ran before).
        planner::Planner planner(config, map);
        InProcessDriver driver(planner);
        World world(eval_scenario(params, crowds[j]), config, options, map);
        rows[j].index = crowds[j].index;
        rows[j].seed = crowds[j].seed;
        rows[j].result = world.run(driver, nullptr);
        std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (rows[j].result.failed()) ++failures;
        if (progress) progress(done, crowds.size(), failures);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      next = crowds.size();
    }
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(crowds.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (crowds_out) *crowds_out = std::move(crowds);
  return rows;
}

RunResult replay_run(const EvalParams& params, const CrowdRecord& crowd, std::ostream* log) {
  const planner::PlannerConfig config = eval_config(params);
  const auto map = eval_map(params, config);
  planner::Planner planner(config, map);
  InProcessDriver driver(planner);
  WorldOptions options;
  options.strategy = planner::to_string(config.strategy);
  World world(eval_scenario(params, crowd), config, options, map);
  if (log == nullptr) return world.run(driver, nullptr);
  RunLogWriter writer(*log);
  return world.run(driver, &writer);
}

std::string summary_json(const EvalParams& params, const std::vector<RunRow>& rows) {
  std::size_t failures = 0, collisions = 0, false_alarm_runs = 0, alarmed_failures = 0;
  long long false_alarms = 0;
  std::uint64_t states = 0, plans = 0;
  std::vector<double> anticipation, robot_v, person_v, solve, speeds;
  std::map<std::string, int> kinds;
  for (const auto& row : rows) {
    const RunResult& r = row.result;
    states += r.states_sent;
    plans += r.plans_received;
    solve.insert(solve.end(), r.solve_ms.begin(), r.solve_ms.end());
    if (r.mean_speed_after_3s) speeds.push_back(*r.mean_speed_after_3s);
    if (r.failed()) {
      ++failures;
      ++kinds[to_string(r.failure)];
      anticipation.push_back(*r.anticipation_time());
      if (r.first_alarm_time >= 0.0 && r.first_alarm_time <= r.failure_time) ++alarmed_failures;
    }
    if (r.collision) {
      ++collisions;
      robot_v.push_back(r.collision->contact.robot_velocity);
      person_v.push_back(r.collision->contact.person_velocity);
    }
    if (false_alarm(r)) {
      ++false_alarm_runs;
      false_alarms += r.alarms;
    }
  }
  const double n = static_cast<double>(rows.size());
  auto rate = [&](std::size_t k) { return rows.empty() ? json(nullptr) : json(k / n); };
  const TimeStats ts = time_stats(solve);
  json kinds_json = json::object();
  for (const auto& [k, v] : kinds) kinds_json[k] = v;
  EvalParams unsharded = params;
  unsharded.shard_index = 0;
  unsharded.shard_count = 1;
  json s = {{"params", params_json(unsharded)},
            {"runs", rows.size()},
            {"failures", failures},
            {"failure_rate", rate(failures)},
            {"collisions", collisions},
            {"collision_rate", rate(collisions)},
            {"failure_kinds", kinds_json},
            {"anticipated_failures", alarmed_failures},
            {"median_anticipation_time", nullable(median(anticipation))},
            {"median_robot_collision_velocity", nullable(median(robot_v))},
            {"median_person_collision_velocity", nullable(median(person_v))},
            {"false_alarms", false_alarms},
            {"false_alarm_runs", false_alarm_runs},
            {"median_mean_speed_after_3s", nullable(median(speeds))},
            {"states_sent", states},
            {"plans_received", plans},
            {"solve_ms",
             ts.count == 0 ? json({{"count", 0}})
                           : json({{"count", ts.count}, {"mean", ts.mean}, {"p50", ts.p50},
                                   {"p90", ts.p90}, {"p99", ts.p99}, {"max", ts.max}})}};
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
  csv << kRunsCsvColumns << '\n';
  for (const auto& row : rows) {
    rows_text << row_json(row).dump() << '\n';
    const RunResult& r = row.result;
    const TimeStats ts = time_stats(r.solve_ms);
    auto stat = [&](double v) { return ts.count ? json(v).dump() : std::string(); };
    csv << row.index << ',' << row.seed << ',' << to_string(r.outcome) << ','
        << (r.failed() ? to_string(r.failure) : "") << ',' << csv_time(r.failure_time) << ','
        << csv_time(r.first_alarm_time) << ',' << csv_number(r.anticipation_time()) << ','
        << (r.collision ? std::to_string(r.collision->person_id) : "") << ','
        << (r.collision ? json(r.collision->contact.robot_velocity).dump() : "") << ','
        << (r.collision ? json(r.collision->contact.person_velocity).dump() : "") << ','
        << (false_alarm(r) ? 1 : 0) << ',' << r.alarms << ',' << r.states_sent << ','
        << r.plans_received << ',' << json(r.distance).dump() << ','
        << csv_number(r.mean_speed_after_3s) << ',' << stat(ts.p50) << ',' << stat(ts.p90) << ','
        << stat(ts.p99) << ',' << stat(ts.max) << '\n';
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

std::vector<RunRow> read_rows(const std::string& dir) {
  std::vector<RunRow> rows;
  try {
    for (const auto& j : read_jsonl(fs::path(dir) / "runs.jsonl")) rows.push_back(row_from_json(j));
  } catch (const json::exception& e) {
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
