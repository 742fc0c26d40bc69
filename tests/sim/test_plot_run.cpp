// scripts/plot_run.py draws what the run log says: a short walk of the
// crossing scenario, in process with the real planner, is logged (and passes
// scripts/check_runlog.py), then tests/sim/test_plot_run.py builds the walk
// figure, the snapshots and the animation from it and compares the drawn
// artists with the log's lines.
#include "checker_util.hpp"

#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/evaluation.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

using namespace safewalk;
using namespace safewalk::sim;
using namespace safewalk::sim::testing;

namespace {

constexpr double kWalkSeconds = 8.0;  // s: the first two crossing people come into view and pass

std::filesystem::path crossing_log() {
  Scenario scenario = load_scenario(std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/crossing.yaml");
  scenario.duration = kWalkSeconds;
  const std::string config_file = default_config_file();
  const planner::PlannerConfig config =
      config_file.empty() ? planner::PlannerConfig{} : planner::load_config(config_file);
  WorldOptions options;
  options.strategy = planner::to_string(config.strategy);
  World world(scenario, config, options);
  planner::Planner planner(config, world.map());
  InProcessDriver driver(planner);
  const auto log = scratch_dir("plot-run") / "crossing.jsonl";
  std::ofstream out(log);
  RunLogWriter writer(out);
  world.run(driver, &writer);
  return log;
}

}  // namespace

TEST(PlotRun, DrawsWhatTheLogSays) {
  const auto log = crossing_log();
  const CheckResult check = check_runlog(log.string());
  ASSERT_EQ(check.status, 0) << check.output;
  const CheckResult plots = run_command(std::string("'") + SAFEWALK_PYTHON + "' '" + SAFEWALK_SOURCE_DIR +
                                        "/tests/sim/test_plot_run.py' '" + log.string() + "' '" +
                                        log.parent_path().string() + "'");
  EXPECT_EQ(plots.status, 0) << plots.output;
}
