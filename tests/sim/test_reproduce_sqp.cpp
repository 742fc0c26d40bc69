// scripts/reproduce_sqp.sh end to end on tiny sizes (--check: two crowds,
// 3 s runs, one seed, one table cell): the seven figure runs over DDS on a
// private domain, the evaluations, the tables, the six figures and the
// markdown. Skipped (GTEST_SKIP) only when the script exits with its skip
// code, which it does only when the configuration reader refuses a non-zero
// step interval as "not supported yet" (a build whose planner keeps the step
// timing fixed); any other failure fails. The runs drawn must pass
// scripts/check_runlog.py. A configuration refused for another
// reason, or missing, is a failure, not a skip.
#include "checker_util.hpp"
#include "private_domain.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace safewalk::sim::testing;
namespace fs = std::filesystem;

namespace {

constexpr int kSkipCode = 77;  // scripts/reproduce_sqp.sh's SKIP_CODE

CheckResult reproduce(const fs::path& out, const std::string& extra_env = "") {
  return run_command("cd '" + std::string(SAFEWALK_SOURCE_DIR) + "' && " + extra_env +
                     " SAFEWALK_BUILD_DIR='" + SAFEWALK_BINARY_DIR + "' SAFEWALK_SQP_OUT='" + out.string() +
                     "' SAFEWALK_SQP_DOMAIN=" + std::to_string(safewalk::test::private_domain_id()) +
                     " scripts/reproduce_sqp.sh --check 2 2");
}

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(ReproduceSqp, RunsEndToEndOnTinySizes) {
  const auto out = scratch_dir("reproduce-sqp") / "check";
  const CheckResult r = reproduce(out);
  if (r.status == kSkipCode) GTEST_SKIP() << r.output;
  ASSERT_EQ(r.status, 0) << r.output;
  // Safe SQP and the line-search baseline (Algorithm 2): seven runs, six figures.
  const std::vector<std::string> figures = {"fig_8_2", "fig_8_3", "fig_8_4", "fig_8_5", "fig_8_6", "fig_8_7"};
  const std::vector<std::string> runs = {"fig82_variable", "fig82_fixed", "fig83",           "walk_safe",
                                         "walk_line_search", "crowd_safe", "crowd_line_search"};
  for (const std::string& fig : figures) {
    const fs::path png = out / "figures" / (fig + ".png");
    EXPECT_TRUE(fs::exists(png) && fs::file_size(png) > 0) << png;
  }
  const std::string md = text_of(out / "results_sqp.md");
  EXPECT_NE(md.find("| feasible after 1 Newton iteration % | 100 |"), std::string::npos) << md;
  EXPECT_NE(md.find("-0.75 (people at -1.5)"), std::string::npos) << md;
  EXPECT_NE(md.find("| variable vs fixed timing | 2 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("Not drawn"), std::string::npos) << md;
  EXPECT_NE(md.find("| scenario, method | sqp_walk, safe | safe | sqp_walk, line_search | line_search |"),
            std::string::npos)
      << md;
  EXPECT_NE(r.output.find("s wall clock"), std::string::npos) << r.output;
  // The runs drawn pass the independent run-log checker, and figure 8.4's
  // count of problems is the number of fresh plans in its log.
  for (const std::string& run : runs) {
    const CheckResult check = check_runlog((out / "runs" / (run + ".jsonl")).string());
    EXPECT_EQ(check.status, 0) << run << ": " << check.output;
  }
  int problems = 0;
  for (const auto& line : read_lines(out / "runs" / "walk_safe.jsonl"))
    if (line.value("type", "") == "step" && line.contains("sqp") && !line["sqp"].is_null()) ++problems;
  EXPECT_GT(problems, 0);
  EXPECT_NE(md.find("| problems | - | " + std::to_string(problems) + " |"), std::string::npos) << md;
}

TEST(ReproduceSqp, AConfigurationRefusedForAnotherReasonFailsInsteadOfSkipping) {
  const auto dir = scratch_dir("reproduce-sqp-bad");
  const auto tables = dir / "tables";
  fs::create_directories(tables);
  for (const char* t : {"8.7", "8.8", "8.9"}) {
    std::ofstream(tables / (std::string(t) + ".yaml")) << "mpc:\n  no_such_key: 1\n";
  }
  const CheckResult r = reproduce(dir / "out", "SAFEWALK_SQP_TABLES='" + tables.string() + "'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("no_such_key"), std::string::npos) << r.output;

  const CheckResult missing = reproduce(dir / "out", "SAFEWALK_SQP_TABLES='" + (dir / "none").string() + "'");
  EXPECT_EQ(missing.status, 1) << missing.output;
  EXPECT_NE(missing.output.find("8.7.yaml"), std::string::npos) << missing.output;
}
