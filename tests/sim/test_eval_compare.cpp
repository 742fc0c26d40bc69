// Pooled summaries of several seeds and paired comparisons on the same crowds
// (eval_io.hpp: pool_outputs, compare_outputs_json) over hand-made evaluation
// folders, and the summary's intervals and progress figures.
#include "checker_util.hpp"

#include "safewalk/sim/eval_io.hpp"
#include "safewalk/sim/intervals.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace safewalk::sim;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

// An evaluation folder of `failed.size()` crowds (crowd i failed when
// failed[i]) with seed `seed`; progress of run i = progress[i].
std::string folder(const std::string& name, const std::string& strategy, std::uint64_t seed,
                   const std::vector<bool>& failed, const std::vector<double>& progress) {
  EvalParams p;
  p.strategy = strategy;
  p.seed = seed;
  p.crowds = static_cast<int>(failed.size());
  std::vector<CrowdRecord> crowds(failed.size());
  std::vector<RunRow> rows(failed.size());
  for (std::size_t i = 0; i < failed.size(); ++i) {
    crowds[i].index = rows[i].index = static_cast<int>(i);
    crowds[i].seed = rows[i].seed = derive_seed(seed, i);
    if (failed[i]) {
      rows[i].result.outcome = RunResult::Outcome::Failure;
      rows[i].result.failure = FailureKind::CopOutsideSupport;
      rows[i].result.failure_time = 1.0;
    }
    rows[i].result.progress = progress[i];
  }
  const auto dir = (scratch_dir("eval-compare") / name).string();
  write_outputs(dir, p, crowds, rows);
  return dir;
}

std::vector<bool> pattern(std::size_t n, std::size_t every) {
  std::vector<bool> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = i % every == 0;
  return v;
}

}  // namespace

TEST(EvalSummaryIntervals, RatesHaveWilsonIntervalsAndProgressIsCounted) {
  const std::vector<double> progress{-1.0, 2.0, 3.0, -0.5, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0};
  const auto dir = folder("summary", "mitigation", 1, pattern(10, 5), progress);  // 2 of 10 failed
  std::ifstream in(dir + "/summary.json");
  const json s = json::parse(in);
  const auto w = wilson_interval(2, 10);
  EXPECT_DOUBLE_EQ(s["ci95"]["failure_rate"][0].get<double>(), w->low);
  EXPECT_DOUBLE_EQ(s["ci95"]["failure_rate"][1].get<double>(), w->high);
  EXPECT_EQ(s["backward_runs"], 2);
  EXPECT_EQ(s["progress_runs"], 10);
  EXPECT_DOUBLE_EQ(s["backward_rate"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s["median_progress"].get<double>(), 4.5);
  const auto& ci = s["ci95"]["median_progress"];
  EXPECT_LE(ci[0].get<double>(), 4.5);
  EXPECT_GE(ci[1].get<double>(), 4.5);
  EXPECT_TRUE(s["goal_reached_rate"].is_null());  // no position goal
  EXPECT_FALSE(s["ci95"].contains("goal_reached_rate"));
  EXPECT_FALSE(s["ci95"].contains("median_anticipation_time") && s["median_anticipation_time"].is_null());
}

TEST(EvalCompare, PairedCountsMcNemarAndPooledSeeds) {
  const std::vector<double> progress(20, 1.0);
  std::vector<bool> a = pattern(20, 10), b = pattern(20, 2);  // a fails crowds 0, 10; b every even crowd
  const auto a1 = folder("a1", "mitigation", 1, a, progress), b1 = folder("b1", "emergency_stop", 1, b, progress);
  const json c = json::parse(compare_outputs_json({a1}, {b1}));
  EXPECT_EQ(c["pairs"], 20);
  EXPECT_EQ(c["a_only"], 0);
  EXPECT_EQ(c["b_only"], 8);
  EXPECT_EQ(c["both"], 2);
  EXPECT_NEAR(c["mcnemar_p"].get<double>(), 2.0 / 256.0, 1e-12);
  EXPECT_DOUBLE_EQ(c["rate_difference"].get<double>(), (2.0 - 10.0) / 20.0);
  EXPECT_EQ(c["a_strategies"], json({"mitigation"}));

  // Two seeds pooled: the pairs of both, and the pooled summary counts every run.
  const auto a2 = folder("a2", "mitigation", 2, a, progress), b2 = folder("b2", "emergency_stop", 2, b, progress);
  const json both = json::parse(compare_outputs_json({a1, a2}, {b1, b2}));
  EXPECT_EQ(both["pairs"], 40);
  EXPECT_EQ(both["b_only"], 16);
  const auto pooled = (scratch_dir("eval-compare") / "pooled").string();
  pool_outputs(pooled, {a1, a2});
  std::ifstream in(pooled + "/summary.json");
  const json s = json::parse(in);
  EXPECT_EQ(s["runs"], 40);
  EXPECT_EQ(s["failures"], 4);
  EXPECT_EQ(s["seeds"], json({1, 2}));
  EXPECT_DOUBLE_EQ(s["ci95"]["failure_rate"][0].get<double>(), wilson_interval(4, 40)->low);

  // Other crowds, other settings: refused.
  const auto other = folder("b3", "emergency_stop", 3, b, progress);
  EXPECT_THROW(compare_outputs_json({a1}, {other}), EvalError);
  EXPECT_THROW(compare_outputs_json({a1}, {}), EvalError);
  EXPECT_THROW(pool_outputs(pooled, {a1, b1}), EvalError);  // two strategies
}
