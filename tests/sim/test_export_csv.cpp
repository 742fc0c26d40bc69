// scripts/export_csv.py on the log of a short in-process run of the crowd
// scenario: one row per step line, in order, under one header row; numbers
// plain and exact (they read back to the log's doubles), null as an empty
// cell, the nearest person recomputed here from the logged people; a missing
// log is one error line and exit status 1.
#include "checker_util.hpp"

#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/evaluation.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>

using namespace safewalk;
using namespace safewalk::sim;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  cells.push_back(cell);
  return cells;
}

std::string export_csv(const std::string& args) {
  return std::string("'") + SAFEWALK_PYTHON + "' '" + SAFEWALK_SOURCE_DIR + "/scripts/export_csv.py' " + args;
}

}  // namespace

TEST(ExportCsv, OneRowPerStepWithTheLogsValues) {
  Scenario scenario = load_scenario(std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/crowd.yaml");
  scenario.duration = 2.0;
  const planner::PlannerConfig config = planner::load_config(default_config_file());
  WorldOptions options;
  options.strategy = planner::to_string(config.strategy);
  World world(scenario, config, options);
  planner::Planner planner(config, world.map());
  InProcessDriver driver(planner);
  const auto dir = scratch_dir("export-csv");
  const auto log = dir / "crowd.jsonl";
  {
    std::ofstream out(log);
    RunLogWriter writer(out);
    (void)world.run(driver, &writer);
  }
  const auto csv = dir / "crowd.csv";
  const auto r = run_command(export_csv("'" + log.string() + "' --out '" + csv.string() + "'"));
  ASSERT_EQ(r.status, 0) << r.output;

  std::vector<json> steps;
  for (const auto& l : read_lines(log))
    if (l["type"] == "step") steps.push_back(l);
  std::ifstream in(csv);
  std::string text;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, text)) rows.push_back(split(text));
  ASSERT_EQ(rows.size(), steps.size() + 1);  // the header row, then one row per step line
  ASSERT_EQ(steps.size(), 21u);              // t = 0 .. 2 s

  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < rows[0].size(); ++c) column[rows[0][c]] = c;
  for (const char* name : {"t", "com_x", "com_y", "jerk_x", "cop_y", "support_side", "status", "collision_delay",
                           "solve_ms", "nearest_person_distance", "nearest_person_id"})
    ASSERT_TRUE(column.count(name)) << name;
  auto cell = [&](std::size_t step, const char* name) { return rows[step + 1][column.at(name)]; };

  bool saw_person = false;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const json& s = steps[k];
    ASSERT_EQ(rows[k + 1].size(), rows[0].size()) << k;
    EXPECT_EQ(std::stod(cell(k, "t")), s["t"].get<double>()) << k;
    EXPECT_EQ(std::stod(cell(k, "com_x")), s["com"][0].get<double>()) << k;  // exact: the doubles round-trip
    EXPECT_EQ(std::stod(cell(k, "com_y")), s["com"][1].get<double>()) << k;
    EXPECT_EQ(std::stod(cell(k, "cop_y")), s["cop"][1].get<double>()) << k;
    EXPECT_EQ(cell(k, "support_side"), s["support"]["side"].get<std::string>()) << k;
    if (s["jerk"].is_null()) {
      EXPECT_EQ(cell(k, "jerk_x"), "") << k;
      EXPECT_EQ(cell(k, "status"), "") << k;
    } else {
      EXPECT_EQ(std::stod(cell(k, "jerk_x")), s["jerk"][0].get<double>()) << k;
      EXPECT_EQ(cell(k, "status"), s["status"].get<std::string>()) << k;
      EXPECT_EQ(std::stoi(cell(k, "collision_delay")), s["collision_delay"].get<int>()) << k;
    }
    std::optional<double> nearest;
    std::uint32_t nearest_id = 0;
    for (const auto& p : s["people"]) {
      const double d = std::hypot(p["x"].get<double>() - s["com"][0].get<double>(),
                                  p["y"].get<double>() - s["com"][1].get<double>());
      if (!nearest || d < *nearest) {
        nearest = d;
        nearest_id = p["id"].get<std::uint32_t>();
      }
    }
    if (nearest) {
      saw_person = true;
      EXPECT_NEAR(std::stod(cell(k, "nearest_person_distance")), *nearest, 1e-12) << k;
      EXPECT_EQ(std::stoul(cell(k, "nearest_person_id")), nearest_id) << k;
    } else {
      EXPECT_EQ(cell(k, "nearest_person_distance"), "") << k;
    }
  }
  EXPECT_TRUE(saw_person) << "the crowd scenario logs people";
  EXPECT_EQ(cell(steps.size() - 1, "jerk_x"), "");  // the last state is not planned
}

TEST(ExportCsv, MissingLogIsOneErrorLine) {
  const auto r = run_command(export_csv("/nonexistent/run.jsonl --out -"));
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.output.rfind("export_csv.py: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/run.jsonl"), std::string::npos) << r.output;
}
