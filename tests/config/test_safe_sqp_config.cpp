// The Safe SQP keys of server.yaml (mpc.step_duration_interval,
// mpc.step_rotation_interval, mpc.tau_min, mpc.tau_max, weights.duration,
// weights.heading, the sqp section): defaults that keep the fixed-timing
// planner, the refusals naming the key (bad ranges, inconsistent bounds,
// names that are not choices), sqp.method line_search read, and
// --print-config's text (to_yaml) reading back to the same values.
#include "config_files.hpp"
#include "safewalk/planner/config.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace safewalk::planner;

namespace {

const std::string kShipped = std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml";

std::string temp_dir() { return test::temp_dir("test_config_safe_sqp"); }
std::string write_config(const std::string& name, const std::string& text) {
  return test::write_file(temp_dir(), name, text);
}
std::string refusal_of(const std::string& name, const std::string& text) {
  return test::refusal(write_config(name, text));
}
using test::contains;

}  // namespace

TEST(config_SafeSqp, DefaultsKeepTheFixedTiming) {
  for (const PlannerConfig& c : {PlannerConfig{}, load_config(kShipped), load_config(write_config("empty", "{}\n"))}) {
    EXPECT_EQ(c.mpc.step_duration_interval, 0.0);
    EXPECT_EQ(c.mpc.step_rotation_interval, 0.0);
    EXPECT_EQ(c.mpc.tau_min, c.mpc.tau);
    EXPECT_EQ(c.mpc.tau_max, c.mpc.tau);
    EXPECT_EQ(c.sqp.method, SqpMethod::Safe);
    EXPECT_EQ(c.sqp.warm_start, SqpWarmStart::Shifted);
    EXPECT_EQ(c.sqp.tolerance, 1e-6);
    EXPECT_EQ(c.sqp.max_iterations, 10);
    EXPECT_EQ(c.validate(), "");
  }
  // Absent bounds follow the file's tau.
  const PlannerConfig c = load_config(write_config("tau", "mpc: {tau: 0.08}\n"));
  EXPECT_EQ(c.mpc.tau_min, 0.08);
  EXPECT_EQ(c.mpc.tau_max, 0.08);
  const PlannerConfig d = load_config(write_config("bounds", "mpc: {tau_min: 0.05, tau_max: 0.15}\n"));
  EXPECT_EQ(d.mpc.tau_min, 0.05);
  EXPECT_EQ(d.mpc.tau_max, 0.15);
}

TEST(config_SafeSqp, BadValuesAreRefusedNamingTheKey) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"mpc:\n  step_duration_interval: -0.01\n",
       "key 'mpc.step_duration_interval': expected a number in [0, 1] s, got '-0.01' (line 2)"},
      {"mpc:\n  step_rotation_interval: -5\n",
       "key 'mpc.step_rotation_interval': expected a number in [0, 60] degrees, got '-5' (line 2)"},
      {"mpc:\n  step_rotation_interval: 61\n",
       "key 'mpc.step_rotation_interval': expected a number in [0, 60] degrees, got '61' (line 2)"},
      {"mpc:\n  tau_min: 0\n", "key 'mpc.tau_min': expected a number in [0.01, 1] s, got '0' (line 2)"},
      {"mpc:\n  tau_min: -0.1\n", "key 'mpc.tau_min': expected a number in [0.01, 1] s, got '-0.1' (line 2)"},
      {"mpc:\n  tau_min: 0.12\n  tau_max: 0.08\n",
       "key 'mpc.tau_min': expected at most mpc.tau_max = 0.08, got '0.12' (line 2)"},
      {"mpc:\n  tau_min: 0.12\n", "key 'mpc.tau_min': expected at most mpc.tau = 0.1, got '0.12' (line 2)"},
      {"mpc:\n  tau: 0.2\n  tau_max: 0.15\n", "key 'mpc.tau': expected at most mpc.tau_max = 0.15, got '0.2' (line 2)"},
      {"mpc:\n  tau_max: 0.05\n", "key 'mpc.tau_max': expected at least mpc.tau = 0.1, got '0.05' (line 2)"},
      {"mpc:\n  tau: 0.05\n  tau_min: 0.08\n  tau_max: 0.12\n",
       "key 'mpc.tau': expected at least mpc.tau_min = 0.08, got '0.05' (line 2)"},
      {"sqp:\n  method: fastest\n", "key 'sqp.method': expected safe or line_search, got 'fastest' (line 2)"},
      {"sqp:\n  warm_start: yesterday\n",
       "key 'sqp.warm_start': expected shifted or two_steps, got 'yesterday' (line 2)"},
      {"sqp:\n  tolerance: 0\n", "key 'sqp.tolerance': expected a number in (0, 0.01], got '0' (line 2)"},
      {"sqp:\n  max_iterations: 0\n", "key 'sqp.max_iterations': expected an integer in [1, 1000], got '0' (line 2)"},
      {"sqp:\n  iterations: 5\n", "unknown key 'sqp.iterations'"},
      {"weights:\n  duration: -1\n", "key 'weights.duration': expected a number in [0, 1e+08], got '-1' (line 2)"},
      {"weights:\n  heading: -1\n", "key 'weights.heading': expected a number in [0, 1e+08], got '-1' (line 2)"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string e = refusal_of("bad" + std::to_string(k++), c.text);
    EXPECT_TRUE(contains(e, c.message)) << c.text << "-> " << e;
  }
}

// The period solves the nonlinear MPC for non-zero intervals (Safe SQP).
TEST(config_SafeSqp, NonZeroIntervalsAreAccepted) {
  const PlannerConfig c = load_config(write_config("intervals", "mpc:\n  tau_min: 0.05\n  tau_max: 0.15\n"
                                                                "  step_duration_interval: 0.08\n"
                                                                "  step_rotation_interval: 30\n"));
  EXPECT_EQ(c.mpc.step_duration_interval, 0.08);
  EXPECT_EQ(c.mpc.step_rotation_interval, 30.0);
  EXPECT_EQ(c.mpc.tau_min, 0.05);
  EXPECT_EQ(c.mpc.tau_max, 0.15);
}

// The line-search SQP (Algorithm 2) is read and validated like Safe SQP.
TEST(config_SafeSqp, LineSearchIsRead) {
  const PlannerConfig c = load_config(write_config(
      "line_search", "mpc: {step_duration_interval: 0.08, tau_min: 0.05, tau_max: 0.15}\nsqp:\n  method: line_search\n"));
  EXPECT_EQ(c.sqp.method, SqpMethod::LineSearch);
  EXPECT_EQ(c.mpc.step_duration_interval, 0.08);
  EXPECT_EQ(c.validate(), "");
  EXPECT_EQ(load_config(write_config("safe", "sqp:\n  method: safe\n")).sqp.method, SqpMethod::Safe);
}

TEST(config_SafeSqp, ValidateChecksTheSameInCode) {
  PlannerConfig c;
  c.mpc.tau_min = 0.12;
  c.mpc.tau_max = 0.08;
  EXPECT_EQ(c.validate(), "mpc.tau_min must be at most mpc.tau_max (got 0.12 > 0.08)");
  c = PlannerConfig{};
  c.mpc.tau = 0.2;
  EXPECT_EQ(c.validate(), "mpc.tau must be in [mpc.tau_min, mpc.tau_max] = [0.1, 0.1] s (got 0.2)");
  c = PlannerConfig{};
  c.mpc.tau_min = 0.0;
  EXPECT_EQ(c.validate(), "mpc.tau_min must be in [0.01, 1] s (got 0)");
  c = PlannerConfig{};
  c.mpc.step_rotation_interval = 75;
  EXPECT_EQ(c.validate(), "mpc.step_rotation_interval must be in [0, 60] degrees (got 75)");
  c = PlannerConfig{};
  c.mpc.step_duration_interval = 0.04;
  EXPECT_EQ(c.validate(), "");
  c = PlannerConfig{};
  c.sqp.method = SqpMethod::LineSearch;
  EXPECT_EQ(c.validate(), "");
  c = PlannerConfig{};
  c.sqp.max_iterations = 0;
  EXPECT_EQ(c.validate(), "sqp.max_iterations must be in [1, 1000] (got 0)");
}

TEST(config_SafeSqp, PrintedConfigReadsBack) {
  PlannerConfig c = load_config(kShipped);
  c.mpc.tau_min = 0.05;
  c.mpc.tau_max = 0.15;
  c.weights.duration = 2.5;
  c.weights.heading = 1.0 / 3.0;
  c.mpc.step_duration_interval = 0.08;
  c.mpc.step_rotation_interval = 30;
  c.sqp.warm_start = SqpWarmStart::TwoSteps;
  c.sqp.tolerance = 1e-7;
  c.sqp.max_iterations = 25;
  const std::string text = to_yaml(c);
  const PlannerConfig back = load_config(write_config("printed", text));
  EXPECT_EQ(to_yaml(back), text);
  EXPECT_EQ(back.mpc.tau_min, 0.05);
  EXPECT_EQ(back.mpc.tau_max, 0.15);
  EXPECT_EQ(back.weights.duration, 2.5);
  EXPECT_EQ(back.weights.heading, 1.0 / 3.0);
  EXPECT_EQ(back.sqp.method, SqpMethod::Safe);
  EXPECT_EQ(back.mpc.step_duration_interval, 0.08);
  EXPECT_EQ(back.mpc.step_rotation_interval, 30.0);
  EXPECT_EQ(back.sqp.warm_start, SqpWarmStart::TwoSteps);
  EXPECT_EQ(back.sqp.tolerance, 1e-7);
  EXPECT_EQ(back.sqp.max_iterations, 25);
  for (const char* key : {"step_duration_interval: 0.08", "step_rotation_interval: 30", "tau_min: 0.05",
                          "tau_max: 0.15", "method: safe", "warm_start: two_steps", "duration: 2.5"})
    EXPECT_TRUE(contains(text, key)) << key << " missing in:\n" << text;
  EXPECT_STREQ(to_string(SqpMethod::Safe), "safe");
  EXPECT_STREQ(to_string(SqpWarmStart::Shifted), "shifted");
}
