// The progress metrics of closed-loop evaluation runs against independent
// computations from the same run: progress along the +x reference is the
// CoM's displacement along x; the CoM path is at least that long; a negative
// smallest person clearance is a collision; the comfort time fits in the run.
#include "checker_util.hpp"

#include "safewalk/sim/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk::sim;

namespace {

constexpr double kSame = 1e-9;  // m: sums of the same displacements in another order

}  // namespace

TEST(EvalProgress, ProgressIsTheDisplacementAlongTheReference) {
  EvalParams p;
  p.config_file = default_config_file();
  p.strategy = "mitigation";
  p.crowds = 4;
  p.seed = 11;
  p.persons = 16;
  p.crowd_speed = 0.5;
  p.position_uncertainty = 0.15;
  p.velocity_uncertainty = 0.1;
  p.duration = 8.0;
  std::vector<CrowdRecord> crowds;
  const auto rows = run_evaluation(p, 2, &crowds);
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const RunResult& r = rows[i].result;
    const Scenario s = eval_scenario(p, crowds[i]);
    ASSERT_TRUE(r.progress.has_value());
    EXPECT_NEAR(*r.progress, r.final_com.position.x() - s.start_com.position.x(), kSame) << i;
    EXPECT_GE(r.distance + kSame, std::abs(*r.progress)) << i;
    ASSERT_TRUE(r.min_person_clearance.has_value());
    EXPECT_EQ(*r.min_person_clearance < 0.0, r.collision.has_value()) << i;
    EXPECT_GE(r.comfort_time, 0.0);
    EXPECT_LE(r.comfort_time, r.end_time + kSame);
    EXPECT_GT(r.jerk_squared_integral, 0.0);
    EXPECT_FALSE(r.position_goal);
  }
}
