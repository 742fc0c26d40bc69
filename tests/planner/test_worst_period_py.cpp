// scripts/worst_period.py over hand-made evaluation folders and a run log:
// per strategy, the run of the largest period in counts (iterations, then
// changes) is named, whatever the wall clock says; in a log, the periods of
// most iterations are listed in that order.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

namespace fs = std::filesystem;

namespace {

const char* kHeader =
    "index,outcome,solve_ms_max,solves_max,iterations_max,changes_max,period_iterations_max,period_changes_max\n";

// Runs the script with `args`; its standard output (stderr joined).
std::string run_script(const std::string& args) {
  const std::string cmd = std::string(SAFEWALK_PYTHON) + " " + SAFEWALK_SOURCE_DIR + "/scripts/worst_period.py " +
                          args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (pipe && fgets(buf.data(), buf.size(), pipe.get()) != nullptr) out += buf.data();
  return out;
}

// The line of `text` that contains `key`, or "".
std::string line_with(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return {};
  const auto begin = text.rfind('\n', at) == std::string::npos ? 0 : text.rfind('\n', at) + 1;
  return text.substr(begin, text.find('\n', at) - begin);
}

}  // namespace

TEST(WorstPeriodPy, NamesEachStrategysLargestPeriodInCountsNotInWallClock) {
  const fs::path root = fs::temp_directory_path() / "safewalk_test_worst_period";
  fs::remove_all(root);
  fs::create_directories(root / "mitigation_dp0_dv0");
  fs::create_directories(root / "deferrable_stop_dp0.30_dv0.05");
  // Run 1 is the slowest in wall clock; run 2 has the largest period (ties
  // on iterations broken by changes: run 2 over run 0).
  std::ofstream(root / "mitigation_dp0_dv0" / "runs.csv") << kHeader << "0,completed,1.0,3,100,200,300,500\n"
                                                           << "1,collision,90.0,3,50,80,120,150\n"
                                                           << "2,collision,2.0,3,100,300,300,700\n";
  std::ofstream(root / "deferrable_stop_dp0.30_dv0.05" / "runs.csv") << kHeader << "0,completed,5.0,12,90,99,600,1200\n"
                                                                      << "1,collision,7.0,12,80,99,410,900\n";
  const std::string out = run_script("runs " + root.string() + " 2");
  const std::string mitigation = line_with(out, "  mitigation  ");
  ASSERT_FALSE(mitigation.empty()) << out;
  EXPECT_NE(mitigation.find("crowd   2"), std::string::npos) << mitigation;
  EXPECT_NE(mitigation.find("period iterations   300  changes   700"), std::string::npos) << mitigation;
  const std::string deferrable = line_with(out, "  deferrable_stop  ");
  EXPECT_NE(deferrable.find("crowd   0"), std::string::npos) << deferrable;

  // A log: the periods of most iterations first, whatever their solve_ms.
  const fs::path log = root / "run.jsonl";
  std::ofstream(log) << "{\"type\":\"header\"}\n"
                     << "{\"type\":\"step\",\"reply\":\"fresh\",\"t\":0.1,\"solve_ms\":9.0,\"iterations\":10,"
                        "\"active_set_changes\":5}\n"
                     << "{\"type\":\"step\",\"reply\":\"fresh\",\"t\":0.2,\"solve_ms\":1.0,\"iterations\":400,"
                        "\"active_set_changes\":50}\n"
                     << "{\"type\":\"step\",\"reply\":\"fresh\",\"t\":0.3,\"solve_ms\":2.0,\"iterations\":400,"
                        "\"active_set_changes\":60}\n";
  const std::string steps = run_script("log " + log.string() + " 2");
  const auto counts = steps.find("largest in counts");
  ASSERT_NE(counts, std::string::npos) << steps;
  const std::string after = steps.substr(counts);
  const auto first = after.find("t   0.30"), second = after.find("t   0.20");
  ASSERT_NE(first, std::string::npos) << steps;
  ASSERT_NE(second, std::string::npos) << steps;
  EXPECT_LT(first, second) << steps;
  EXPECT_EQ(after.find("t   0.10"), std::string::npos) << steps;  // only the top 2
  fs::remove_all(root);
}
