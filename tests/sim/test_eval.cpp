// The batch evaluator, closed loop with the real planner: determinism
// whatever the number of threads, sharding + merge == one run, replay == the
// batch run, and the executable's CLI.
#include "checker_util.hpp"

#include "safewalk/sim/eval_io.hpp"
#include "safewalk/sim/evaluation.hpp"

#include <gtest/gtest.h>

using namespace safewalk::sim;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

EvalParams small_eval() {
  EvalParams p;
  p.config_file = default_config_file();
  p.crowds = 4;
  p.seed = 3;
  p.persons = 16;
  p.crowd_speed = 1.0;
  p.duration = 6.0;
  return p;
}

// What must not depend on threads/shards (solve times are wall-clock).
json essential(const RunRow& row) {
  const RunResult& r = row.result;
  return {row.index, row.seed, to_string(r.outcome), to_string(r.failure), r.failure_time,
          r.first_alarm_time, r.alarms, r.states_sent, r.plans_received, r.distance,
          r.collision ? json(r.collision->contact.person_velocity) : json(nullptr), r.solves_max, r.iterations_max,
          r.changes_max};
}

std::string text_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// runs.csv without its solve-time columns (the last four).
// The rows without their wall-clock cells (the solve_ms_* columns).
std::vector<std::string> csv_without_times(const std::filesystem::path& file) {
  std::vector<std::string> rows;
  std::istringstream in(text_of(file));
  std::string line;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::size_t from = 0;
    for (std::size_t comma; (comma = line.find(',', from)) != std::string::npos; from = comma + 1)
      cells.push_back(line.substr(from, comma - from));
    cells.push_back(line.substr(from));
    if (keep.empty())
      for (const auto& name : cells) keep.push_back(name.rfind("solve_ms_", 0) != 0);
    std::string row;
    for (std::size_t c = 0; c < cells.size(); ++c)
      if (c >= keep.size() || keep[c]) row += (row.empty() ? "" : ",") + cells[c];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST(Eval, ResultsDoNotDependOnThreadsAndShardsMergeToTheSameOutput) {
  const EvalParams p = small_eval();
  std::vector<CrowdRecord> crowds;
  const auto one = run_evaluation(p, 1, &crowds);
  const auto two = run_evaluation(p, 2, nullptr);
  ASSERT_EQ(one.size(), 4u);
  ASSERT_EQ(two.size(), 4u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(essential(one[i]), essential(two[i]));
    EXPECT_EQ(one[i].result.states_sent, one[i].result.plans_received);
    // The planner's work, within the configured limits of one solve.
    EXPECT_GE(one[i].result.solves_max, 1u);
    EXPECT_GT(one[i].result.iterations_max, 0u);
    EXPECT_LT(one[i].result.iterations_max, static_cast<std::uint32_t>(safewalk::planner::kDefaultMaxIterations));
  }

  const auto dir = scratch_dir("eval");
  write_outputs((dir / "full").string(), p, crowds, one);
  for (int shard = 0; shard < 2; ++shard) {
    EvalParams ps = p;
    ps.shard_index = shard;
    ps.shard_count = 2;
    std::vector<CrowdRecord> shard_crowds;
    const auto rows = run_evaluation(ps, 1, &shard_crowds);
    for (const auto& r : rows) EXPECT_EQ(r.index % 2, shard);
    write_outputs((dir / ("shard" + std::to_string(shard))).string(), ps, shard_crowds, rows);
  }
  merge_outputs((dir / "merged").string(), {(dir / "shard1").string(), (dir / "shard0").string()});
  EXPECT_EQ(text_of(dir / "full" / "crowds.jsonl"), text_of(dir / "merged" / "crowds.jsonl"));
  EXPECT_EQ(text_of(dir / "full" / "params.json"), text_of(dir / "merged" / "params.json"));
  EXPECT_EQ(csv_without_times(dir / "full" / "runs.csv"), csv_without_times(dir / "merged" / "runs.csv"));
  json full = json::parse(text_of(dir / "full" / "summary.json"));
  json merged = json::parse(text_of(dir / "merged" / "summary.json"));
  for (json* summary : {&full, &merged}) {  // the wall-clock solve times
    summary->erase("solve_ms");
    summary->erase("median_run_solve_ms_p50");
    summary->at("ci95").erase("median_run_solve_ms_p50");
  }
  EXPECT_EQ(full, merged);
  // Merging a shard twice or missing one is refused.
  EXPECT_THROW(merge_outputs((dir / "bad").string(), {(dir / "shard0").string()}), EvalError);
  EXPECT_THROW(merge_outputs((dir / "bad").string(), {(dir / "shard0").string(), (dir / "shard0").string()}),
               EvalError);

  // Replay: the stored crowd gives the same run, and its log passes the checker.
  const auto stored = read_crowds((dir / "full").string());
  ASSERT_EQ(stored.size(), 4u);
  const auto log_file = dir / "replay2.jsonl";
  RunResult replayed;
  {
    std::ofstream log(log_file);
    replayed = replay_run(read_params((dir / "full").string()), stored[2], &log);
  }
  EXPECT_EQ(essential(RunRow{2, stored[2].seed, replayed}), essential(one[2]));
  const CheckResult check = check_runlog(log_file.string());
  EXPECT_EQ(check.status, 0) << check.output;
}

TEST(Eval, CommandLine) {
  const auto dir = scratch_dir("eval-cli");
  const std::string exe = SAFEWALK_EVAL_EXE;
  const auto a = run_command(exe + " --crowds 2 --persons 8 --crowd-speed 0.5 --horizon 1.0 --fov 2"
                                   " --dp 0.15 --dv 0.05 --duration 3 --seed 5 --jobs 2 --shard 0/2 --out " +
                             (dir / "s0").string());
  ASSERT_EQ(a.status, 0) << a.output;
  const auto b = run_command(exe + " --crowds 2 --persons 8 --crowd-speed 0.5 --horizon 1.0 --fov 2"
                                   " --dp 0.15 --dv 0.05 --duration 3 --seed 5 --shard 1/2 --out " +
                             (dir / "s1").string());
  ASSERT_EQ(b.status, 0) << b.output;
  const auto m = run_command(exe + " merge --out " + (dir / "all").string() + " " + (dir / "s0").string() +
                             " " + (dir / "s1").string());
  ASSERT_EQ(m.status, 0) << m.output;
  const json s = json::parse(text_of(dir / "all" / "summary.json"));
  EXPECT_EQ(s["runs"], 2);
  EXPECT_EQ(s["params"]["persons"], 8);
  EXPECT_DOUBLE_EQ(s["params"]["position_uncertainty"].get<double>(), 0.15);
  const auto header = csv_without_times(dir / "all" / "runs.csv").front();
  EXPECT_EQ(header.rfind("index,seed,outcome,failure,failure_time,first_alarm_time,anticipation_time", 0), 0u);
  const auto r = run_command(exe + " --replay " + (dir / "all").string() + " --crowd 1 --log " +
                             (dir / "r1.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(check_runlog((dir / "r1.jsonl").string()).status, 0);

  const auto bad = run_command(exe + " --shard 3 --out " + (dir / "x").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("--shard: expects I/K"), std::string::npos) << bad.output;
  const auto strategy = run_command(exe + " --strategy bogus --crowds 1 --out " + (dir / "x").string());
  EXPECT_NE(strategy.status, 0);
  EXPECT_NE(strategy.output.find("bogus"), std::string::npos) << strategy.output;
}

TEST(Eval, MapIsGivenToThePlannerAndTheWorldAndTheReplayDrawsIt) {
  const auto dir = scratch_dir("eval-map");
  const std::string exe = SAFEWALK_EVAL_EXE;
  const auto a = run_command(exe + " --map doorway --crowds 2 --persons 4 --duration 6 --seed 3 --out " +
                             (dir / "e").string());
  ASSERT_EQ(a.status, 0) << a.output;
  const json params = json::parse(text_of(dir / "e" / "params.json"));
  const std::string map_file = params["map"].get<std::string>();
  EXPECT_EQ(map_file, safewalk::obstacles::generated_map_dir() + "/doorway.bt");  // stored resolved
  const auto r = run_command(exe + " --replay " + (dir / "e").string() + " --crowd 0 --log " +
                             (dir / "r0.jsonl").string());
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_TRUE(std::filesystem::exists(dir / "r0.jsonl.map.json"));
  const auto lines = read_lines(dir / "r0.jsonl");
  EXPECT_EQ(lines.front()["map"], map_file);
  int with_map = 0;  // the planner has the map: its plans see the room's walls
  for (const auto& l : lines)
    if (l["type"] == "step" && l.contains("obstacle_clearance") && l["obstacle_clearance"].get<double>() < 0.5 * safewalk::planner::kNoObstacleClearance)
      ++with_map;
  EXPECT_GT(with_map, 50);
  EXPECT_FALSE(lines.back()["min_obstacle_clearance"].is_null());
  EXPECT_NE(lines.back()["failure"], "obstacle_contact");
  const CheckResult check = check_runlog((dir / "r0.jsonl").string());
  EXPECT_EQ(check.status, 0) << check.output;
  EXPECT_NE(check.output.find("obstacles checked"), std::string::npos) << check.output;

  const auto bad = run_command(exe + " --map no_such_map --crowds 1 --out " + (dir / "x").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_EQ(bad.output.rfind("safewalk-eval: map 'no_such_map': file not found", 0), 0u) << bad.output;
}
