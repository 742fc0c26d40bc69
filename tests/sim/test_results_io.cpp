// The one serializer of a run's result (result_json.hpp) and the evaluator's
// files built on it: a result written and read back is the same result; the
// run log's summary line, runs.jsonl and runs.csv carry the same fields under
// the same names; the summary figures of hand-made rows.
#include "checker_util.hpp"
#include "result_json.hpp"

#include "safewalk/sim/eval_io.hpp"
#include "safewalk/sim/run_log.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <sstream>

using namespace safewalk::sim;
using namespace safewalk::sim::json_io;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

// Every field away from its default, with values that are not round in binary.
RunResult collision_result() {
  RunResult r;
  r.outcome = RunResult::Outcome::Collision;
  r.failure = FailureKind::Collision;
  r.failure_detail = "person 3 within D_robot + D_person";
  r.failure_time = 7.3;
  r.end_time = 7.3;
  r.first_alarm_time = 6.1;
  r.alarms = 2;
  CollisionInfo hit;
  hit.person_id = 3;
  hit.time = 7.3;
  hit.contact.colliding = true;
  hit.contact.distance = 0.9876543210987654;
  hit.contact.clearance = 0.9876543210987654 - 1.0;
  hit.contact.normal = Vec2(0.8, -0.6);
  hit.contact.robot_velocity = -0.1234567;
  hit.contact.person_velocity = 0.7654321;
  r.collision = hit;
  r.goal_reached_time = 1.7;
  r.min_obstacle_clearance = 0.0123456789;
  r.states_sent = 73;
  r.plans_received = 72;
  r.plans_stale = 1;
  r.solve_ms = {0.31, 0.47, 1.0 / 3.0};
  r.wait_ms = {0.5, 0.6, 2.0 / 3.0};
  r.sqp_iterations_max = 7;  // the nonlinear MPC's figures
  r.sqp_first_feasible_max = 3;
  r.sqp_relaxed = 2;
  r.sqp_factorizations_p50 = 12.5;
  r.plan_tau_min = 0.08;
  r.plan_tau_max = 0.1234567;
  r.perception.observations = 73;  // the sensor's counts (perception.hpp)
  r.perception.reported = 500;
  r.perception.occluded = 40;
  r.perception.missed = 9;
  r.perception.pairs = 500;
  r.perception.covered_pairs = 431;
  r.perception.samples = 9000;
  r.perception.covered_samples = 8800;
  r.perception.max_error = 0.4321;
  r.solves_max = 12;
  r.iterations_max = 1047;
  r.changes_max = 1118;
  r.distance = 3.14159265358979;
  r.mean_speed_after_3s = 0.4321;
  r.mean_forward_speed_after_3s = 0.4123;
  r.final_com = {Vec2(3.1, -0.2), Vec2(0.41, 0.03), Vec2(-0.7, 0.11)};
  r.final_support = Footstep{Vec2(3.2, -0.15), 0.05, safewalk::planner::Side::Right, 6.4, 0.8};
  r.capture_point_in_support = true;
  r.progress = -1.2345678;
  r.position_goal = true;
  r.min_person_clearance = -0.0123456;
  r.comfort_time = 2.7;
  r.jerk_squared_integral = 123.456789;
  return r;
}

void expect_same(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.failure_detail, b.failure_detail);
  EXPECT_EQ(a.failure_time, b.failure_time);
  EXPECT_EQ(a.end_time, b.end_time);
  EXPECT_EQ(a.first_alarm_time, b.first_alarm_time);
  EXPECT_EQ(a.alarms, b.alarms);
  ASSERT_EQ(a.collision.has_value(), b.collision.has_value());
  if (a.collision) {
    EXPECT_EQ(a.collision->person_id, b.collision->person_id);
    EXPECT_EQ(a.collision->time, b.collision->time);
    EXPECT_EQ(a.collision->contact.colliding, b.collision->contact.colliding);
    EXPECT_EQ(a.collision->contact.distance, b.collision->contact.distance);
    EXPECT_EQ(a.collision->contact.clearance, b.collision->contact.clearance);
    EXPECT_EQ(a.collision->contact.normal, b.collision->contact.normal);
    EXPECT_EQ(a.collision->contact.robot_velocity, b.collision->contact.robot_velocity);
    EXPECT_EQ(a.collision->contact.person_velocity, b.collision->contact.person_velocity);
  }
  EXPECT_EQ(a.goal_reached_time, b.goal_reached_time);
  EXPECT_EQ(a.min_obstacle_clearance, b.min_obstacle_clearance);
  EXPECT_EQ(a.states_sent, b.states_sent);
  EXPECT_EQ(a.plans_received, b.plans_received);
  EXPECT_EQ(a.plans_stale, b.plans_stale);
  EXPECT_EQ(a.solve_ms, b.solve_ms);
  EXPECT_EQ(a.wait_ms, b.wait_ms);
  EXPECT_EQ(a.solves_max, b.solves_max);
  EXPECT_EQ(a.iterations_max, b.iterations_max);
  EXPECT_EQ(a.changes_max, b.changes_max);
  EXPECT_EQ(a.sqp_iterations_max, b.sqp_iterations_max);
  EXPECT_EQ(a.sqp_first_feasible_max, b.sqp_first_feasible_max);
  EXPECT_EQ(a.sqp_relaxed, b.sqp_relaxed);
  EXPECT_EQ(a.sqp_factorizations_p50, b.sqp_factorizations_p50);
  EXPECT_EQ(a.plan_tau_min, b.plan_tau_min);
  EXPECT_EQ(a.plan_tau_max, b.plan_tau_max);
  EXPECT_EQ(a.perception.observations, b.perception.observations);
  EXPECT_EQ(a.perception.reported, b.perception.reported);
  EXPECT_EQ(a.perception.occluded, b.perception.occluded);
  EXPECT_EQ(a.perception.missed, b.perception.missed);
  EXPECT_EQ(a.perception.pairs, b.perception.pairs);
  EXPECT_EQ(a.perception.covered_pairs, b.perception.covered_pairs);
  EXPECT_EQ(a.perception.samples, b.perception.samples);
  EXPECT_EQ(a.perception.covered_samples, b.perception.covered_samples);
  EXPECT_EQ(a.perception.max_error, b.perception.max_error);
  EXPECT_EQ(a.distance, b.distance);
  EXPECT_EQ(a.mean_speed_after_3s, b.mean_speed_after_3s);
  EXPECT_EQ(a.mean_forward_speed_after_3s, b.mean_forward_speed_after_3s);
  EXPECT_EQ(a.final_com.position, b.final_com.position);
  EXPECT_EQ(a.final_com.velocity, b.final_com.velocity);
  EXPECT_EQ(a.final_com.acceleration, b.final_com.acceleration);
  EXPECT_EQ(a.final_support.position, b.final_support.position);
  EXPECT_EQ(a.final_support.theta, b.final_support.theta);
  EXPECT_EQ(a.final_support.side, b.final_support.side);
  EXPECT_EQ(a.final_support.start_time, b.final_support.start_time);
  EXPECT_EQ(a.final_support.duration, b.final_support.duration);
  EXPECT_EQ(a.capture_point_in_support, b.capture_point_in_support);
  EXPECT_EQ(a.progress, b.progress);
  EXPECT_EQ(a.position_goal, b.position_goal);
  EXPECT_EQ(a.min_person_clearance, b.min_person_clearance);
  EXPECT_EQ(a.comfort_time, b.comfort_time);
  EXPECT_EQ(a.jerk_squared_integral, b.jerk_squared_integral);
}

std::set<std::string> keys(const json& j) {
  std::set<std::string> k;
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

TEST(RunResultJson, FullRoundTripThroughTheTextIsTheSameResult) {
  const RunResult r = collision_result();
  const json j = run_result_json(r, ResultDetail::Full);
  const RunResult back = run_result_from_json(json::parse(j.dump()));
  expect_same(r, back);
  EXPECT_EQ(run_result_json(back, ResultDetail::Full), j);

  RunResult completed;  // nothing happened: null times, no collision
  completed.final_com.position = Vec2(1.0, 0.0);
  const json c = run_result_json(completed, ResultDetail::Full);
  EXPECT_TRUE(c["failure_time"].is_null());
  EXPECT_TRUE(c["first_alarm_time"].is_null());
  EXPECT_TRUE(c["anticipation_time"].is_null());
  EXPECT_TRUE(c["collision"].is_null());
  EXPECT_EQ(c["failure"], "none");
  EXPECT_EQ(c["solve_ms"]["count"], 0);
  EXPECT_TRUE(c["solve_ms"]["p50"].is_null());
  expect_same(completed, run_result_from_json(json::parse(c.dump())));
}

TEST(RunResultJson, SummaryIsTheFullJsonWithoutTheRowsDetail) {
  const RunResult r = collision_result();
  const json summary = run_result_json(r, ResultDetail::Summary);
  const json full = run_result_json(r, ResultDetail::Full);
  EXPECT_EQ(keys(summary),
            (std::set<std::string>{"outcome", "failure", "failure_detail", "failure_time", "end_time", "distance",
                                   "final_com", "final_com_vel", "mean_speed_after_3s",
                                   "mean_forward_speed_after_3s", "failures", "collisions", "alarms",
                                   "first_alarm_time", "anticipation_time", "goal_reached_time",
                                   "position_goal", "goal_reached", "progress", "min_person_clearance",
                                   "comfort_time", "jerk_squared_integral", "min_obstacle_clearance", "capture_point_in_support", "states_sent",
                                   "plans_received", "plans_stale", "solve_ms", "wait_ms", "solves_max",
                                   "iterations_max", "changes_max", "period_iterations_max",
                                   "period_changes_max", "collision", "perception",
                                   // the nonlinear MPC and the periods' lengths
                                   "sqp_iterations_max", "sqp_first_feasible_max", "sqp_relaxed",
                                   "sqp_factorizations_p50", "plan_tau_min", "plan_tau_max"}));
  for (const auto& [key, value] : summary.items()) {
    if (key == "collision") continue;
    EXPECT_EQ(full.at(key), value) << key;
  }
  for (const auto& [key, value] : summary["collision"].items()) EXPECT_EQ(full["collision"].at(key), value) << key;
  EXPECT_EQ(keys(summary["collision"]), (std::set<std::string>{"person_id", "t", "robot_velocity", "person_velocity"}));
  EXPECT_EQ(full["solve_ms_per_plan"], json(r.solve_ms));
  EXPECT_DOUBLE_EQ(summary["anticipation_time"].get<double>(), 7.3 - 6.1);
  EXPECT_EQ(summary["failures"], 1);
  EXPECT_EQ(summary["collisions"], 1);
  EXPECT_EQ(summary["solve_ms"]["max"], 0.47);
}

TEST(RunResultJson, UnknownNamesAreRefused) {
  json j = run_result_json(collision_result(), ResultDetail::Full);
  j["failure"] = "tripped";
  EXPECT_THROW(run_result_from_json(j), std::invalid_argument);
  j = run_result_json(collision_result(), ResultDetail::Full);
  j["outcome"] = "maybe";
  EXPECT_THROW(run_result_from_json(j), std::invalid_argument);
  j = run_result_json(collision_result(), ResultDetail::Full);
  j.erase("end_time");
  EXPECT_THROW(run_result_from_json(j), json::exception);
}

TEST(RunResultJson, RunLogSummaryLineIsTheSerializedResult) {
  Scenario s;
  s.name = "serialized";
  const RunResult r = collision_result();
  std::ostringstream text;
  RunLogWriter(text).summary(s, r);
  json line = json::parse(text.str());
  EXPECT_EQ(line["type"], "summary");
  EXPECT_EQ(line["scenario"], "serialized");
  line.erase("type");
  line.erase("scenario");
  // The realtime loop's liveness figures, written by the run log only.
  EXPECT_EQ(line["planner_lost"], 0);
  EXPECT_EQ(line["period_overruns"], 0);
  for (const char* key : {"planner_lost", "period_overruns", "max_period_lateness_ms"}) line.erase(key);
  EXPECT_EQ(line, run_result_json(r, ResultDetail::Summary));
}

TEST(EvalIo, RowsWrittenAndReadBackAreTheSameAndTheCsvHasTheirFields) {
  std::vector<RunRow> rows(3);
  rows[0] = RunRow{0, 11, collision_result()};
  rows[1].index = 1;
  rows[1].seed = 12;
  rows[1].result.alarms = 3;  // a false alarm: alarms in a run that did not fail
  rows[1].result.solve_ms = {0.25};
  rows[2].index = 2;
  rows[2].seed = 13;
  rows[2].result.outcome = RunResult::Outcome::Failure;
  rows[2].result.failure = FailureKind::CopOutsideSupport;
  rows[2].result.failure_time = 2.0;
  std::vector<CrowdRecord> crowds(3);
  for (int i = 0; i < 3; ++i) {
    crowds[i].index = i;
    crowds[i].seed = 11 + static_cast<std::uint64_t>(i);
    Person p;
    p.id = static_cast<std::uint32_t>(i);
    p.position = Vec2(2.0 + 0.1 * i, -1.0 / 3.0);
    p.velocity = Vec2(-0.5, 0.05);
    p.radius = 0.5;
    crowds[i].people = {p};
  }
  EvalParams params;
  params.crowds = 3;
  const auto dir = scratch_dir("results-io") / "out";
  write_outputs(dir.string(), params, crowds, rows);

  const auto back = read_rows(dir.string());
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(back[i].index, rows[i].index);
    EXPECT_EQ(back[i].seed, rows[i].seed);
    expect_same(back[i].result, rows[i].result);
  }
  const auto crowds_back = read_crowds(dir.string());
  ASSERT_EQ(crowds_back.size(), 3u);
  EXPECT_EQ(crowds_back[2].people.at(0).position, crowds[2].people[0].position);
  EXPECT_EQ(read_crowd(dir.string(), 1).seed, 12u);
  EXPECT_THROW(read_crowd(dir.string(), 5), EvalError);

  // runs.csv: the header is kRunsCsvColumns, every cell the row's field.
  std::ifstream in(dir / "runs.csv");
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  ASSERT_EQ(header.size(), kRunsCsvColumns.size());
  for (std::size_t c = 0; c < header.size(); ++c) EXPECT_EQ(header[c], kRunsCsvColumns[c]);
  std::vector<std::map<std::string, std::string>> table;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < cells.size(); ++c) row[header[c]] = cells[c];
    table.push_back(row);
  }
  ASSERT_EQ(table.size(), 3u);
  EXPECT_EQ(table[0]["failure"], "collision");
  EXPECT_EQ(table[0]["collision_person_id"], "3");
  EXPECT_EQ(table[0]["collision_robot_velocity"], "-0.1234567");
  EXPECT_EQ(table[0]["collision_person_velocity"], "0.7654321");
  EXPECT_EQ(std::stod(table[0]["anticipation_time"]), 7.3 - 6.1);
  EXPECT_EQ(table[0]["distance"], "3.14159265358979");
  EXPECT_EQ(table[0]["solve_ms_max"], "0.47");
  EXPECT_EQ(table[0]["solves_max"], "12");
  EXPECT_EQ(table[0]["iterations_max"], "1047");
  EXPECT_EQ(table[0]["changes_max"], "1118");
  EXPECT_EQ(table[1]["iterations_max"], "0");
  EXPECT_EQ(table[0]["false_alarm"], "0");
  EXPECT_EQ(table[1]["outcome"], "completed");
  EXPECT_EQ(table[1]["failure"], "");  // a run that did not fail
  EXPECT_EQ(table[1]["failure_time"], "");
  EXPECT_EQ(table[1]["collision_person_id"], "");
  EXPECT_EQ(table[1]["false_alarm"], "1");
  EXPECT_EQ(table[1]["solve_ms_p50"], "0.25");
  EXPECT_EQ(table[2]["failure"], "cop_outside_support");
  EXPECT_EQ(table[2]["anticipation_time"], "0.0");
  EXPECT_EQ(table[2]["solve_ms_p50"], "");
  EXPECT_EQ(table[0]["progress"], "-1.2345678");
  EXPECT_EQ(table[0]["goal_reached"], "1");  // a position goal, reached at 1.7 s
  EXPECT_EQ(table[0]["goal_reached_time"], "1.7");
  EXPECT_EQ(table[0]["min_person_clearance"], "-0.0123456");
  EXPECT_EQ(table[0]["comfort_time"], "2.7");
  EXPECT_EQ(table[0]["jerk_squared_integral"], "123.456789");
  EXPECT_EQ(table[1]["goal_reached"], "");  // no position goal
  EXPECT_EQ(table[1]["progress"], "");      // no goal with a direction

  // The same names in runs.jsonl and in the run log's summary line.
  const auto jsonl = read_lines(dir / "runs.jsonl");
  ASSERT_EQ(jsonl.size(), 3u);
  const json summary = run_result_json(rows[0].result, ResultDetail::Summary);
  for (const auto& [key, value] : summary.items()) {
    if (key != "collision") {
      EXPECT_EQ(jsonl[0].at(key), value) << key;
    }
  }
  EXPECT_EQ(jsonl[1]["false_alarm"], 1);
}
TEST(EvalIo, SummaryFigures) {
  // Rates and medians from hand-made rows.
  EvalParams p;
  std::vector<RunRow> rows(4);
  for (int i = 0; i < 4; ++i) rows[i].index = i;
  rows[0].result.outcome = RunResult::Outcome::Collision;
  rows[0].result.failure = FailureKind::Collision;
  rows[0].result.failure_time = 5.0;
  rows[0].result.first_alarm_time = 3.2;
  rows[0].result.alarms = 1;
  rows[0].result.collision = CollisionInfo{1, 5.0, {}};
  rows[0].result.collision->contact.robot_velocity = -0.2;
  rows[0].result.collision->contact.person_velocity = 0.4;
  rows[1].result.outcome = RunResult::Outcome::Failure;
  rows[1].result.failure = FailureKind::CopOutsideSupport;
  rows[1].result.failure_time = 2.0;  // no alarm: anticipation 0
  rows[2].result.alarms = 2;          // alarms in a run that did not fail
  rows[3].result.solve_ms = {1.0, 2.0, 3.0};
  rows[1].result.iterations_max = 40;  // the largest of each, from different runs
  rows[2].result.iterations_max = 30;
  rows[2].result.changes_max = 70;
  rows[3].result.solves_max = 12;
  const json s = json::parse(summary_json(p, rows));
  EXPECT_DOUBLE_EQ(s["failure_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s["collision_rate"].get<double>(), 0.25);
  EXPECT_NEAR(s["median_anticipation_time"].get<double>(), (1.8 + 0.0) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s["median_robot_collision_velocity"].get<double>(), -0.2);
  EXPECT_DOUBLE_EQ(s["median_person_collision_velocity"].get<double>(), 0.4);
  EXPECT_EQ(s["false_alarms"], 2);
  EXPECT_EQ(s["false_alarm_runs"], 1);
  EXPECT_DOUBLE_EQ(s["solve_ms"]["p50"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(s["solve_ms"]["p90"].get<double>(), 2.8);
  EXPECT_DOUBLE_EQ(s["solve_ms"]["max"].get<double>(), 3.0);
  EXPECT_EQ(s["solves_max"], 12);
  EXPECT_EQ(s["iterations_max"], 40);
  EXPECT_EQ(s["changes_max"], 70);
  // The same figures in memory, and summary.json's failure kinds by name.
  const EvalSummary figures = summarize(rows);
  EXPECT_EQ(figures.runs, 4u);
  EXPECT_EQ(figures.anticipated_failures, 1u);  // the collision, alarmed at 3.2 s
  EXPECT_EQ(figures.failure_kinds, (std::map<FailureKind, int>{{FailureKind::Collision, 1},
                                                                {FailureKind::CopOutsideSupport, 1}}));
  EXPECT_EQ(s["failure_kinds"], json({{"collision", 1}, {"cop_outside_support", 1}}));
  EXPECT_EQ(s["anticipated_failures"], 1);
  EXPECT_EQ(figures.solve_ms, (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(s["failure_rate"], *figures.failure_rate);
  rows.resize(1);
  rows[0] = RunRow{};
  const json none = json::parse(summary_json(p, rows));
  EXPECT_TRUE(none["median_person_collision_velocity"].is_null());
  EXPECT_TRUE(none["median_anticipation_time"].is_null());
  EXPECT_TRUE(json::parse(summary_json(p, {}))["failure_rate"].is_null());  // no runs: no rate
}

