// safewalk-eval --no-continuation (EvalParams::stopping_continuation): the
// runs are those of the evaluation with the planner's stopping
// continuations, column for column but the solver's work, which is less;
// the choice is stored in params.json, so that a replay plans as the batch.
#include "checker_util.hpp"

#include "safewalk/sim/eval_io.hpp"
#include "safewalk/sim/evaluation.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace safewalk::sim;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

EvalParams small_eval() {
  EvalParams p;
  p.config_file = default_config_file();
  p.crowds = 4;
  p.seed = 5;
  p.persons = 16;
  p.crowd_speed = 0.5;
  p.position_uncertainty = 0.15;
  p.velocity_uncertainty = 0.1;
  p.duration = 8.0;
  return p;
}

// Everything of a run but the solver's work and the wall-clock times.
json outcome(const RunRow& row) {
  const RunResult& r = row.result;
  return {row.index,
          row.seed,
          to_string(r.outcome),
          to_string(r.failure),
          r.failure_time,
          r.end_time,
          r.first_alarm_time,
          r.alarms,
          r.states_sent,
          r.plans_received,
          r.plans_stale,
          r.distance,
          r.collision ? json(r.collision->contact.person_velocity) : json(nullptr),
          r.progress ? json(*r.progress) : json(nullptr),
          r.min_person_clearance ? json(*r.min_person_clearance) : json(nullptr)};
}

}  // namespace

TEST(EvalNoContinuation, SameRunsWithLessSolverWork) {
  EvalParams with = small_eval();
  EvalParams without = with;
  without.stopping_continuation = false;
  const auto a = run_evaluation(with, 2, nullptr);
  const auto b = run_evaluation(without, 2, nullptr);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  int less = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(outcome(a[i]), outcome(b[i])) << "run " << i;
    // A run follows a continuation only after a PLAN_SOLVER_FAILURE
    // without samples; these runs never do (the flag's premise).
    EXPECT_EQ(a[i].result.plans_stale, 0u) << "run " << i;
    EXPECT_LE(b[i].result.solves_max, a[i].result.solves_max) << "run " << i;
    EXPECT_LE(b[i].result.period_iterations_max, a[i].result.period_iterations_max) << "run " << i;
    if (b[i].result.solves_max < a[i].result.solves_max) ++less;
  }
  EXPECT_GT(less, 0);  // among people the continuations are solves of their own
}

TEST(EvalNoContinuation, StoredInParamsAndReadAsOnWhenAbsent) {
  EvalParams p = small_eval();
  p.crowds = 1;
  p.duration = 1.0;
  p.stopping_continuation = false;
  std::vector<CrowdRecord> crowds;
  const auto rows = run_evaluation(p, 1, &crowds);
  const auto dir = scratch_dir("eval_no_continuation");
  write_outputs((dir / "off").string(), p, crowds, rows);
  EXPECT_FALSE(read_params((dir / "off").string()).stopping_continuation);
  EXPECT_FALSE(eval_config(read_params((dir / "off").string())).stopping_continuation);

  // A params.json written without the key (an older evaluation): continuations.
  json params;
  {
    std::ifstream in(dir / "off" / "params.json");
    in >> params;
  }
  ASSERT_TRUE(params.contains("stopping_continuation"));
  params.erase("stopping_continuation");
  {
    std::ofstream out(dir / "off" / "params.json");
    out << params.dump();
  }
  EXPECT_TRUE(read_params((dir / "off").string()).stopping_continuation);
  EXPECT_TRUE(eval_config(small_eval()).stopping_continuation);  // the default
}

TEST(EvalNoContinuation, CommandLineFlag) {
  const auto dir = scratch_dir("eval_no_continuation_cli");
  for (const bool off : {false, true}) {
    const auto out = dir / (off ? "off" : "on");
    const std::string cmd = std::string("'") + SAFEWALK_EVAL_EXE + "' --crowds 1 --duration 1 --persons 4 --out '" +
                            out.string() + "'" + (off ? " --no-continuation" : "") + " > /dev/null 2>&1";
    ASSERT_EQ(run_command(cmd).status, 0) << cmd;
    EXPECT_EQ(read_params(out.string()).stopping_continuation, !off) << cmd;
  }
}
