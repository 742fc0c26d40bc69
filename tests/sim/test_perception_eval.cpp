// The sensor model in the batch evaluator, closed loop with the real planner:
// a perfect sensor against the constant-velocity crowd is covered by any
// D_p, D_v (even 0); noise leaves the crowds as they were and uncovers some
// of it; the sensor is kept in params.json, so a replay is the batch run;
// runs.csv has the coverage columns; bad sensor flags exit 2.
#include "checker_util.hpp"

#include "safewalk/sim/eval_io.hpp"
#include "safewalk/sim/evaluation.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

using namespace safewalk::sim;
using namespace safewalk::sim::testing;

namespace {

EvalParams small_eval() {
  EvalParams p;
  p.config_file = default_config_file();
  p.crowds = 2;
  p.seed = 5;
  p.duration = 4.0;
  p.position_uncertainty = 0.0;
  p.velocity_uncertainty = 0.0;
  return p;
}

}  // namespace

TEST(PerceptionEval, PerfectSensorCoveredNoiseNotAndCrowdsUnchanged) {
  const EvalParams perfect = small_eval();
  EvalParams noisy = perfect;
  noisy.sensor.position_noise = 0.05;
  noisy.sensor.velocity_noise = 0.1;
  std::vector<CrowdRecord> crowds_perfect, crowds_noisy;
  const auto rows_perfect = run_evaluation(perfect, 2, &crowds_perfect);
  const auto rows_noisy = run_evaluation(noisy, 2, &crowds_noisy);
  ASSERT_EQ(rows_perfect.size(), 2u);
  for (std::size_t i = 0; i < rows_perfect.size(); ++i) {
    const PerceptionStats& a = rows_perfect[i].result.perception;
    const PerceptionStats& b = rows_noisy[i].result.perception;
    EXPECT_GT(a.pairs, 0u);
    EXPECT_EQ(*a.coverage(), 1.0) << "crowd " << i;
    EXPECT_LT(*b.coverage(), 0.05) << "crowd " << i;  // D_p = 0: any position error is uncovered
    EXPECT_EQ(a.occluded + a.missed, 0u);
    ASSERT_EQ(crowds_perfect[i].people.size(), crowds_noisy[i].people.size());
    for (std::size_t k = 0; k < crowds_perfect[i].people.size(); ++k)
      EXPECT_EQ(crowds_perfect[i].people[k].position, crowds_noisy[i].people[k].position);
  }
}

TEST(PerceptionEval, ReplayKeepsTheSensorAndCsvHasCoverage) {
  EvalParams p = small_eval();
  p.crowds = 1;
  p.position_uncertainty = 0.15;
  p.velocity_uncertainty = 0.1;
  p.sensor.position_noise = 0.05;
  p.sensor.velocity_noise = 0.1;
  p.sensor.miss_probability = 0.1;
  p.sensor.miss_periods = 2;
  p.sensor.latency = 0.1;
  p.sensor.occlusion = Occlusion::People;
  p.sensor.occlusion_rays = 3;
  p.sensor.occlusion_fraction = 0.5;
  std::vector<CrowdRecord> crowds;
  const auto rows = run_evaluation(p, 1, &crowds);
  const auto dir = scratch_dir("perception-eval");
  write_outputs(dir.string(), p, crowds, rows);
  const EvalParams back = read_params(dir.string());
  EXPECT_EQ(back.sensor.position_noise, 0.05);
  EXPECT_EQ(back.sensor.miss_periods, 2);
  EXPECT_EQ(back.sensor.occlusion, Occlusion::People);
  EXPECT_EQ(back.sensor.occlusion_fraction, 0.5);
  const RunResult again = replay_run(back, read_crowd(dir.string(), 0), nullptr);
  const PerceptionStats& a = rows[0].result.perception;
  EXPECT_EQ(again.perception.pairs, a.pairs);
  EXPECT_EQ(again.perception.covered_pairs, a.covered_pairs);
  EXPECT_EQ(again.perception.missed, a.missed);
  EXPECT_EQ(again.distance, rows[0].result.distance);
  EXPECT_GT(a.missed, 0u);
  std::ifstream csv(dir / "runs.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find(",period_changes_max,perception_coverage,perception_sample_coverage,perception_max_error,"),
            std::string::npos)
      << header;
}

TEST(PerceptionEval, BadSensorFlagsExit2) {
  const auto dir = scratch_dir("perception-eval-cli");
  for (const std::string flag : {"--occlusion sometimes", "--miss-prob 1.5", "--pos-noise -0.1",
                                 "--miss-periods 0", "--occlusion-fraction 0", "--latency 11",
                                 "--occlusion-rays 0"}) {
    const auto r = run_command(std::string(SAFEWALK_EVAL_EXE) + " --crowds 1 --duration 0.5 --out '" +
                               (dir / "x").string() + "' " + flag);
    EXPECT_EQ(r.status, 2) << flag << ": " << r.output;
    EXPECT_NE(r.output.find(flag.substr(0, flag.find(' '))), std::string::npos) << r.output;
  }
}
