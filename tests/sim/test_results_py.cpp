// scripts/results.py tables over hand-made reproduction folders: the pooled
// rate with its interval and the per-seed rates land in their cells, a thesis
// value outside our interval is marked, one inside is not, and the paired
// comparisons are listed; results.py crowds likewise.
#include "checker_util.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace safewalk::sim::testing;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& file, const json& j) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << j.dump(2) << "\n";
}

// A summary.json with the fields results.py reads.
json summary(double failure_rate, double low, double high, int crowds) {
  return {{"params", {{"crowds", crowds}}},
          {"failure_rate", failure_rate},
          {"collision_rate", failure_rate},
          {"failure_kinds", {{"collision", 1}}},
          {"median_robot_collision_velocity", 0.0},
          {"median_person_collision_velocity", 0.45},
          {"median_progress", -0.75},
          {"backward_rate", 0.6},
          {"solve_ms", {{"p50", 0.7}, {"p99", 4.0}}},
          {"ci95",
           {{"failure_rate", {low, high}},
            {"median_robot_collision_velocity", {0.0, 0.0}},
            {"median_person_collision_velocity", {0.40, 0.50}},
            {"median_progress", {-1.0, -0.5}},
            {"backward_rate", {0.55, 0.65}}}}};
}

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(ResultsPy, TablesShowPooledRatesPerSeedRatesAndMarkTheThesisOutsideTheInterval) {
  const auto root = scratch_dir("results-py") / "tables";
  // Emergency stop at (0.15, 0.10): ours 44% [38, 50], thesis 38% (outside, marked);
  // at (0, 0): ours 24% [20, 29], thesis 27% (inside, not marked).
  write(root / "pooled" / "emergency_stop_dp0.15_dv0.10" / "summary.json", summary(0.44, 0.384, 0.497, 100));
  write(root / "pooled" / "emergency_stop_dp0_dv0" / "summary.json", summary(0.24, 0.20, 0.29, 100));
  const double seeds[3] = {0.44, 0.48, 0.40};
  for (int s = 1; s <= 3; ++s) {
    write(root / ("seed" + std::to_string(s)) / "emergency_stop_dp0.15_dv0.10" / "summary.json",
          summary(seeds[s - 1], 0.3, 0.6, 100));
    write(root / ("seed" + std::to_string(s)) / "emergency_stop_dp0_dv0" / "summary.json", summary(0.24, 0.1, 0.4, 100));
  }
  write(root / "paired" / "mitigation_vs_emergency_stop_dp0.15_dv0.10_pooled.json",
        {{"pairs", 300}, {"a_failure_rate", 0.2}, {"b_failure_rate", 0.44}, {"a_only", 0}, {"b_only", 73},
         {"rate_difference", -0.24}, {"rate_difference_ci95", {-0.29, -0.19}}, {"mcnemar_p", 1e-20}});
  const auto md = root / "tables.md";
  const auto r = run_command(std::string("'") + SAFEWALK_PYTHON + "' '" + SAFEWALK_SOURCE_DIR +
                             "/scripts/results.py' tables '" + root.string() + "' '" + md.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string text = text_of(md);
  EXPECT_NE(text.find("| 0.15 | 0.10 | 44 [38, 50] | 44 / 48 / 40 | 38 † |"), std::string::npos) << text;
  EXPECT_NE(text.find("| 0 | 0 | 24 [20, 29] | 24 / 24 / 24 | 27 |"), std::string::npos) << text;
  EXPECT_NE(text.find("| -0.75 [-1.00, -0.50] | 60 [55, 65] |"), std::string::npos) << text;
  EXPECT_NE(text.find("| mitigation vs emergency_stop, D_p 0.15, D_v 0.10, seeds pooled | 300 | 20 | 44 | 0 | 73 "
                      "| -24 [-29, -19] | <1e-4 |"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("Table 8.6"), std::string::npos);  // strategies not run are left out

  // A folder without seed folders: one line, exit 1.
  const auto bad = run_command(std::string("'") + SAFEWALK_PYTHON + "' '" + SAFEWALK_SOURCE_DIR +
                               "/scripts/results.py' tables '" + (root / "pooled").string() + "' '" +
                               md.string() + "'");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.output.find("no seed<S>/ folder"), std::string::npos) << bad.output;
}

// scripts/results.py crowds: a pooled cell lands in its sensor's table with
// its interval, a paired comparison in its list, and what is written below
// the tables-end line of an existing file is kept.
TEST(ResultsPy, CrowdsTablesShowTheCellsAndKeepTheTextBelowThem) {
  const auto root = scratch_dir("results-py-crowds") / "crowds";
  json s = summary(0.06, 0.04, 0.11, 100);
  s["runs"] = 200;
  s["median_min_person_clearance"] = 0.23;
  s["median_comfort_time"] = 9.7;
  s["ci95"]["median_min_person_clearance"] = {0.22, 0.23};
  s["ci95"]["median_comfort_time"] = {9.1, 10.3};
  write(root / "pooled" / "mitigation_orca_perfect" / "summary.json", s);
  write(root / "seed1" / "mitigation_orca_perfect" / "summary.json", s);
  write(root / "paired" / "mitigation_vs_emergency_stop_orca_perfect.json",
        {{"pairs", 200}, {"a_failure_rate", 0.06}, {"b_failure_rate", 0.12}, {"a_only", 12}, {"b_only", 22},
         {"rate_difference", -0.05}, {"rate_difference_ci95", {-0.10, 0.0}}, {"mcnemar_p", 0.12}});
  const auto md = root / "crowds.md";
  std::ofstream(md) << "old tables\n<!-- tables end -->\n\nOur reading.\n";
  const auto r = run_command(std::string("'") + SAFEWALK_PYTHON + "' '" + SAFEWALK_SOURCE_DIR +
                             "/scripts/results.py' crowds '" + root.string() + "' '" + md.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string text = text_of(md);
  EXPECT_NE(text.find("| ORCA (reciprocal velocity obstacles) | mitigation | 6 [4, 11] | 6 | -0.75 [-1.00, -0.50] "
                      "| 60 [55, 65] | 0.23 [0.22, 0.23] | 9.7 [9.1, 10.3] | 200 |"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("| mitigation vs emergency_stop, orca, perfect | 200 | 6 | 12 | 12 | 22 | -5 [-10, +0] | 0.12 |"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("old tables"), std::string::npos) << text;
  EXPECT_NE(text.find("<!-- tables end -->\n\nOur reading.\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("social force (Helbing-Molnar) | mitigation"), std::string::npos);  // cells not run are left out
}
