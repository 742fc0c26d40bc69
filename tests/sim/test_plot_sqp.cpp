// scripts/plot_sqp.py draws what the run log says: tests/sim/test_plot_sqp.py
// writes synthetic version-3 run logs with known content (variable tau,
// rotated feet, SQP statistics), builds figures 8.2, 8.3 and 8.4-8.7 from them
// and compares the drawn data and the reported counts with its own
// computation; version-2 logs and logs without SQP statistics are refused
// with one line.
#include "checker_util.hpp"

#include <gtest/gtest.h>

using namespace safewalk::sim::testing;

TEST(PlotSqp, DrawsWhatTheSyntheticLogsSay) {
  const auto scratch = scratch_dir("plot-sqp");
  const CheckResult r = run_command(std::string("'") + SAFEWALK_PYTHON + "' '" + SAFEWALK_SOURCE_DIR +
                                    "/tests/sim/test_plot_sqp.py' '" + scratch.string() + "'");
  EXPECT_EQ(r.status, 0) << r.output;
}
