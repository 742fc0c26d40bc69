// server.yaml through load_config: the shipped configuration loads with the
// documented defaults; a misspelt key, a repeated key, a value of the wrong
// type and each implausible value are refused naming the key, the value, the
// range and the line; the executables print that one line and exit 1 before
// any DDS participant exists.
#include "config_files.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/version.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace safewalk::planner;
namespace fs = std::filesystem;

namespace {

const std::string kShipped = std::string(SAFEWALK_SOURCE_DIR) + "/config/server.yaml";

std::string temp_dir() { return test::temp_dir("test_config_server"); }
std::string write_config(const std::string& name, const std::string& text) {
  return test::write_file(temp_dir(), name, text);
}
using test::contains;
using test::refusal;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(config_Server, ShippedConfigLoadsWithTheDefaults) {
  const PlannerConfig c = load_config(kShipped);
  const PlannerConfig d;
  // Bit for bit: the file holds the defaults of config.hpp.
  EXPECT_EQ(c.robot.com_height, d.robot.com_height);
  EXPECT_EQ(c.robot.gravity, d.robot.gravity);
  EXPECT_EQ(c.robot.foot_length, d.robot.foot_length);
  EXPECT_EQ(c.robot.foot_width, d.robot.foot_width);
  EXPECT_EQ(c.robot.stride_W, d.robot.stride_W);
  EXPECT_EQ(c.robot.stride_L, d.robot.stride_L);
  EXPECT_EQ(c.robot.d0, d.robot.d0);
  EXPECT_EQ(c.robot.robot_radius, d.robot.robot_radius);
  EXPECT_EQ(c.robot.person_radius, d.robot.person_radius);
  EXPECT_EQ(c.robot.obstacle_radius, d.robot.obstacle_radius);
  EXPECT_EQ(c.robot.body_height, d.robot.body_height);
  EXPECT_EQ(c.mpc.tau, d.mpc.tau);
  EXPECT_EQ(c.mpc.samples_per_step, d.mpc.samples_per_step);
  EXPECT_EQ(c.mpc.horizon_samples, d.mpc.horizon_samples);
  EXPECT_EQ(c.mpc.min_horizon_samples, d.mpc.min_horizon_samples);
  EXPECT_EQ(c.mpc.max_jerk, d.mpc.max_jerk);
  EXPECT_EQ(c.mpc.terminal_rest, d.mpc.terminal_rest);
  EXPECT_EQ(c.mpc.jerk_unit, d.mpc.jerk_unit);
  EXPECT_EQ(c.mpc.reach_speed, d.mpc.reach_speed);
  EXPECT_EQ(c.mpc.state_margin, d.mpc.state_margin);
  EXPECT_EQ(c.weights.velocity, d.weights.velocity);
  EXPECT_EQ(c.weights.cop_centre, d.weights.cop_centre);
  EXPECT_EQ(c.weights.jerk, d.weights.jerk);
  EXPECT_EQ(c.weights.capture_point, d.weights.capture_point);
  EXPECT_EQ(c.weights.comfort, d.weights.comfort);
  EXPECT_EQ(c.crowd.fov, d.crowd.fov);
  EXPECT_EQ(c.crowd.position_uncertainty, d.crowd.position_uncertainty);
  EXPECT_EQ(c.crowd.velocity_uncertainty, d.crowd.velocity_uncertainty);
  EXPECT_EQ(c.crowd.comfort_distance, d.crowd.comfort_distance);
  EXPECT_EQ(c.crowd.safety_margin, d.crowd.safety_margin);
  EXPECT_EQ(c.crowd.max_people, d.crowd.max_people);
  EXPECT_EQ(c.crowd.split_uncertainty, d.crowd.split_uncertainty);
  EXPECT_EQ(c.goal.default_max_speed, d.goal.default_max_speed);
  EXPECT_EQ(c.goal.max_speed_limit, d.goal.max_speed_limit);
  EXPECT_EQ(c.goal.max_goal_distance, d.goal.max_goal_distance);
  EXPECT_EQ(c.goal.position_tolerance, d.goal.position_tolerance);
  EXPECT_EQ(c.goal.stop_speed, d.goal.stop_speed);
  EXPECT_EQ(c.goal.settle_speed, d.goal.settle_speed);
  EXPECT_EQ(c.goal.approach_time, d.goal.approach_time);
  EXPECT_EQ(c.solver.feasibility_tolerance, d.solver.feasibility_tolerance);
  EXPECT_EQ(c.solver.dual_tolerance, d.solver.dual_tolerance);
  EXPECT_EQ(c.solver.max_iterations, d.solver.max_iterations);
  EXPECT_EQ(c.solver.max_active_set_changes, d.solver.max_active_set_changes);
  EXPECT_EQ(c.solver.time_limit, d.solver.time_limit);
  EXPECT_EQ(c.period_budget.max_iterations, d.period_budget.max_iterations);
  EXPECT_EQ(c.period_budget.max_active_set_changes, d.period_budget.max_active_set_changes);
  EXPECT_EQ(c.solver.regularization, d.solver.regularization);
  EXPECT_EQ(c.solver.identification_weight, d.solver.identification_weight);
  EXPECT_EQ(c.strategy, d.strategy);
  EXPECT_EQ(c.map_file, "");
  EXPECT_EQ(d.validate(), "");
}

TEST(config_Server, EveryShippedConfigAndItsVariantsLoad) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(std::string(SAFEWALK_SOURCE_DIR) + "/config")) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    EXPECT_EQ(refusal(entry.path().string()), "") << entry.path();
  }
  EXPECT_GE(count, 1);
  // The variants the scripts and the docs derive from it: split uncertainty,
  // a longer CoM region, no comfort objective, each strategy.
  std::string text = read_text(kShipped);
  const auto variant = [&](const std::string& from, const std::string& to) {
    std::string v = text;
    const auto at = v.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) v.replace(at, from.size(), to);
    return v;
  };
  EXPECT_TRUE(load_config(write_config("split", variant("split_uncertainty: false", "split_uncertainty: true")))
                  .crowd.split_uncertainty);
  EXPECT_EQ(load_config(write_config("stride", variant("stride_L: 0.30", "stride_L: 0.40"))).robot.stride_L, 0.40);
  EXPECT_EQ(load_config(write_config("comfort", variant("  comfort: 1.0", "  comfort: 0"))).weights.comfort, 0.0);
  for (const char* s : {"emergency_stop", "deferrable_stop", "mitigation", "mitigation_relaxed", "collision_first"})
    EXPECT_STREQ(to_string(load_config(write_config(s, variant("strategy: mitigation", std::string("strategy: ") + s)))
                               .strategy),
                 s);
}

TEST(config_Server, AMisspeltKeyIsRefusedWithTheExpectedKeys) {
  const std::string path = write_config("misspelt", "strategy: mitigation\nmpc:\n  tau: 0.1\n  horizon_sampels: 18\n");
  const std::string e = refusal(path);
  EXPECT_EQ(e.rfind("config '" + path + "': unknown key 'mpc.horizon_sampels' (expected one of: horizon_samples, ", 0),
            0u)
      << e;
  EXPECT_TRUE(contains(e, "min_horizon_samples")) << e;
  EXPECT_TRUE(contains(e, "(line 4)")) << e;
  EXPECT_TRUE(contains(refusal(write_config("top", "robto: {com_height: 0.8}\n")),
                       "unknown key 'robto' (expected one of: robot, "));
  EXPECT_TRUE(contains(refusal(write_config("nested", "solver: {max_iteration: 10}\n")),
                       "unknown key 'solver.max_iteration' (expected one of: max_iterations, "));
}

TEST(config_Server, ImplausibleValuesAreRefusedWithKeyValueAndRange) {
  struct Case {
    const char* section;
    const char* key;
    const char* value;
    const char* range;
  };
  const Case cases[] = {
      {"mpc", "tau", "1e-6", "[0.01, 1] s"},
      {"mpc", "tau", "100", "[0.01, 1] s"},
      {"robot", "com_height", "1e-9", "[0.2, 3] m"},
      {"robot", "obstacle_radius", "1e9", "(0, 5) m"},
      {"robot", "robot_radius", "0", "(0, 5) m"},
      {"robot", "gravity", "-9.81", "[1, 30] m/s^2"},
      {"weights", "velocity", "1e20", "(0, 1e+08]"},
      {"weights", "jerk", "-1", "[0, 1e+08]"},
      {"mpc", "horizon_samples", "1000", "[2, 200]"},
      {"crowd", "fov", "0", "(0, 100] m"},
      {"crowd", "safety_margin", "-0.01", "[0, 1] m"},
      {"goal", "max_speed_limit", "40", "(0, 5] m/s"},
      {"solver", "identification_weight", "1", "[0, 1)"},
      {"solver", "max_iterations", "0", "[1, 10000000]"},
      {"solver", "max_active_set_changes", "0", "[1, 10000000]"},
      {"solver", "period_max_iterations", "-1", "[0, 10000000]"},
      {"solver", "period_max_active_set_changes", "20000000", "[0, 10000000]"},
      {"solver", "time_limit", "-0.001", "[0, 60] s"},
      {"solver", "time_limit", "100", "[0, 60] s"},
  };
  for (const Case& c : cases) {
    const std::string path =
        write_config("implausible", std::string("strategy: mitigation\n") + c.section + ":\n  " + c.key + ": " + c.value + "\n");
    const std::string e = refusal(path);
    const std::string key = std::string(c.section) + "." + c.key;
    EXPECT_TRUE(contains(e, "config '" + path + "': key '" + key + "'")) << e;
    EXPECT_TRUE(contains(e, std::string("got '") + c.value + "'")) << e;
    EXPECT_TRUE(contains(e, c.range)) << e;
    EXPECT_TRUE(contains(e, "(line 3)")) << e;
  }
  EXPECT_EQ(refusal(write_config("tau", "mpc:\n  tau: 100\n")),
            "config '" + temp_dir() + "/tau.yaml': key 'mpc.tau': expected a number in [0.01, 1] s, got '100' (line 2)");
}

TEST(config_Server, TypesDuplicatesAndConsistencyAreChecked) {
  EXPECT_TRUE(contains(refusal(write_config("type", "mpc:\n  horizon_samples: many\n")),
                       "key 'mpc.horizon_samples': expected an integer in [2, 200], got 'many' (line 2)"));
  EXPECT_TRUE(contains(refusal(write_config("bool", "mpc:\n  terminal_rest: sometimes\n")),
                       "key 'mpc.terminal_rest': expected true or false, got 'sometimes'"));
  EXPECT_TRUE(contains(refusal(write_config("section", "mpc: 3\n")), "key 'mpc': expected a mapping, got '3'"));
  EXPECT_TRUE(contains(refusal(write_config("strategy", "strategy: fastest\n")),
                       "key 'strategy': expected emergency_stop, deferrable_stop, mitigation, mitigation_relaxed or "
                       "collision_first, got 'fastest' (line 1)"));
  EXPECT_TRUE(contains(refusal(write_config("duplicate", "mpc:\n  tau: 0.1\n  tau: 0.2\n")),
                       "duplicate key 'mpc.tau' (first at line 2) (line 3)"));
  EXPECT_TRUE(contains(refusal(write_config("list", "- tau\n")), "expected a mapping at the top level"));
  EXPECT_TRUE(contains(refusal(write_config("min_horizon", "mpc:\n  horizon_samples: 10\n  min_horizon_samples: 12\n")),
                       "key 'mpc.min_horizon_samples': expected at most mpc.horizon_samples = 10, got '12' (line 3)"));
  EXPECT_TRUE(contains(refusal(write_config("min_default", "mpc: {horizon_samples: 4}\n")),
                       "mpc.min_horizon_samples must be in [1, horizon_samples] (got 8)"));
  EXPECT_TRUE(contains(refusal(write_config("speeds", "goal: {default_max_speed: 1.5, max_speed_limit: 1.0}\n")),
                       "key 'goal.default_max_speed': expected at most goal.max_speed_limit = 1, got '1.5' (line 1)"));
  EXPECT_EQ(refusal("/nonexistent/server.yaml"), "config '/nonexistent/server.yaml': file not found");
  // A null value keeps the default; obstacle_radius defaults to robot_radius.
  const PlannerConfig c = load_config(write_config("null", "mpc:\n  tau:\nrobot: {robot_radius: 0.4}\n"));
  EXPECT_EQ(c.mpc.tau, 0.1);
  EXPECT_EQ(c.robot.obstacle_radius, 0.4);
}

// --print-config's text reads back to the same configuration, every value to
// the last bit, whatever the values (here every number moved off its default).
TEST(config_Server, PrintedConfigReadsBackBitForBit) {
  PlannerConfig c = load_config(kShipped);
  c.strategy = Strategy::DeferrableStop;
  c.mpc.tau = 0.1 + 1e-16 * 3;  // a double that needs all 17 digits
  c.mpc.tau_min = c.mpc.tau_max = c.mpc.tau;  // tau stays within [tau_min, tau_max]
  c.robot.com_height = 0.81234567890123;
  c.crowd.split_uncertainty = !c.crowd.split_uncertainty;
  c.solver.max_iterations = 1234;
  c.period_budget.max_iterations = 4321;
  c.period_budget.max_active_set_changes = 5678;
  c.goal.position_tolerance = 1.0 / 3.0;
  const std::string text = to_yaml(c);
  const PlannerConfig back = load_config(write_config("printed", text));
  EXPECT_EQ(to_yaml(back), text);
  EXPECT_EQ(back.period_budget.max_iterations, 4321);
  EXPECT_EQ(back.period_budget.max_active_set_changes, 5678);
  EXPECT_EQ(back.strategy, Strategy::DeferrableStop);
  EXPECT_EQ(back.mpc.tau, c.mpc.tau);
  EXPECT_EQ(back.robot.com_height, c.robot.com_height);
  EXPECT_EQ(back.goal.position_tolerance, c.goal.position_tolerance);
  EXPECT_EQ(back.crowd.split_uncertainty, c.crowd.split_uncertainty);
  EXPECT_EQ(back.solver.max_iterations, 1234);
  // Every key of the shipped file is printed.
  for (const char* key : {"com_height:", "horizon_samples:", "comfort:", "split_uncertainty:", "approach_time:",
                          "identification_weight:", "strategy: deferrable_stop"})
    EXPECT_TRUE(contains(text, key)) << key << " missing in:\n" << text;
}

TEST(config_Server, ValidateChecksTheSameRanges) {
  PlannerConfig c;
  c.mpc.tau = 100;
  EXPECT_EQ(c.validate(), "mpc.tau must be in [0.01, 1] s (got 100)");
  c = PlannerConfig{};
  c.robot.com_height = 1e-9;
  EXPECT_EQ(c.validate(), "robot.com_height must be in [0.2, 3] m (got 1e-09)");
  c = PlannerConfig{};
  c.weights.velocity = 1e20;
  EXPECT_EQ(c.validate(), "weights.velocity must be in (0, 1e+08] (got 1e+20)");
  c = PlannerConfig{};
  c.robot.obstacle_radius = 1e9;
  EXPECT_EQ(c.validate(), "robot.obstacle_radius must be in (0, 5) m (got 1e+09)");
  c = PlannerConfig{};
  c.crowd.max_people = -1;
  EXPECT_EQ(c.validate(), "crowd.max_people must be in [0, 100000] (got -1)");
}

// ---- the executables ----------------------------------------------------------

namespace {

struct Outcome {
  int status = -1;
  std::string out, err;
};

Outcome run(const std::string& command) {
  const std::string out = temp_dir() + "/run.out", err = temp_dir() + "/run.err";
  const int rc = std::system((command + " > " + out + " 2> " + err).c_str());
  Outcome r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

void expect_one_line_refusal(const Outcome& r, const std::string& line) {
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(r.err, line + "\n");
}

const char* const kMisspelt = "mpc:\n  horizon_sampels: 18\n";

std::string misspelt_message(const std::string& path) {
  return "config '" + path +
         "': unknown key 'mpc.horizon_sampels' (expected one of: horizon_samples, min_horizon_samples, "
         "reach_speed, terminal_rest, max_jerk, jerk_unit, state_margin, tau_min, tau_max, tau, samples_per_step, "
         "step_duration_interval, step_rotation_interval) (line 2)";
}

}  // namespace

#ifdef SAFEWALK_SERVER_EXE
// Domain 999 is refused when the DDS participant is created: a config error
// printed instead proves the config is read before any participant exists.
TEST(config_Executables, ServerRefusesABadConfigBeforeDds) {
  const std::string path = write_config("server_misspelt", kMisspelt);
  const Outcome r = run(std::string(SAFEWALK_SERVER_EXE) + " --domain 999 --config " + path);
  expect_one_line_refusal(r, "safewalk-server: " + misspelt_message(path));
  EXPECT_EQ(r.out, "");
  const std::string tau = write_config("server_tau", "mpc: {tau: 1e-6}\n");
  expect_one_line_refusal(run(std::string(SAFEWALK_SERVER_EXE) + " --domain 999 --config " + tau),
                          "safewalk-server: config '" + tau +
                              "': key 'mpc.tau': expected a number in [0.01, 1] s, got '1e-6' (line 1)");
}
#endif

#ifdef SAFEWALK_SERVER_EXE
TEST(config_Executables, ServerPrintsItsVersionAndEffectiveConfig) {
  const Outcome v = run(std::string(SAFEWALK_SERVER_EXE) + " --version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out, std::string("safewalk-server ") + safewalk::kVersion + "\n");
  const Outcome p = run(std::string(SAFEWALK_SERVER_EXE) + " --print-config --strategy emergency_stop");
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_TRUE(contains(p.out, "strategy: emergency_stop\n")) << p.out;
  PlannerConfig expected = load_config(kShipped);
  expected.strategy = Strategy::EmergencyStop;
  EXPECT_EQ(p.out, to_yaml(expected));
}

// Usage errors exit 2 with CLI11's message; content errors exit 1.
TEST(config_Executables, UsageErrorsExitTwo) {
  for (const char* exe : {SAFEWALK_SERVER_EXE,
#ifdef SAFEWALK_EVAL_EXE
                          SAFEWALK_EVAL_EXE,
#endif
#ifdef SAFEWALK_SIM_EXE
                          SAFEWALK_SIM_EXE,
#endif
                      }) {
    const Outcome r = run(std::string(exe) + " --no-such-flag");
    EXPECT_EQ(r.status, 2) << exe << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "Run with --help")) << r.err;
  }
  const Outcome domain = run(std::string(SAFEWALK_SERVER_EXE) + " --domain many");
  EXPECT_EQ(domain.status, 2) << domain.err;
}
#endif

#ifdef SAFEWALK_EVAL_EXE
TEST(config_Executables, EvalRefusesABadConfig) {
  const std::string path = write_config("eval_misspelt", kMisspelt);
  const std::string out = temp_dir() + "/eval_out";
  fs::remove_all(out);
  const Outcome r = run(std::string(SAFEWALK_EVAL_EXE) + " --crowds 1 --duration 1 --config " + path + " --out " + out);
  expect_one_line_refusal(r, "safewalk-eval: " + misspelt_message(path));
  EXPECT_FALSE(fs::exists(out + "/runs.csv"));
}
#endif

#ifdef SAFEWALK_SIM_EXE
TEST(config_Executables, SimRefusesABadConfigBeforeDds) {
  const std::string path = write_config("sim_misspelt", kMisspelt);
  const Outcome r = run(std::string(SAFEWALK_SIM_EXE) + " --scenario " + SAFEWALK_SOURCE_DIR +
                    "/config/scenarios/demo.yaml --domain 999 --config " + path);
  expect_one_line_refusal(r, "safewalk-sim: " + misspelt_message(path));
}
#endif

// map_sha256 pins the config's map: its own digest loads (and --print-config
// prints it back), another digest is refused naming both at the key's line,
// a malformed or orphan pin is refused.
TEST(config_Server, APinnedMapMustHaveItsDigest) {
  const std::string map = safewalk::obstacles::resolve_map_path("corridor");
  const std::string digest = safewalk::obstacles::file_sha256(map);
  const std::string good = write_config("pinned", "map: " + map + "\nmap_sha256: " + digest + "\n");
  const PlannerConfig c = load_config(good);
  EXPECT_EQ(c.map_sha256, digest);
  EXPECT_TRUE(contains(to_yaml(c), "map_sha256: " + digest));
  EXPECT_EQ(load_config(write_config("printed_pin", to_yaml(c))).map_sha256, digest);
  const std::string other(64, '0');
  const std::string bad = write_config("mispinned", "map: " + map + "\nmap_sha256: " + other + "\n");
  EXPECT_EQ(refusal(bad), "config '" + bad + "': key 'map_sha256': expected the SHA-256 of map '" + map + "', " +
                              digest + ", got '" + other + "' (line 2)");
  EXPECT_TRUE(contains(refusal(write_config("short_pin", "map: " + map + "\nmap_sha256: abc\n")),
                       "key 'map_sha256': expected the map's SHA-256 (64 lower-case hex digits"));
  EXPECT_TRUE(contains(refusal(write_config("orphan_pin", "map_sha256: " + digest + "\n")),
                       "key 'map_sha256': expected no pin: 'map' names no map"));
  EXPECT_TRUE(contains(refusal(write_config("missing_pin", "map: nowhere.bt\nmap_sha256: " + digest + "\n")),
                       "key 'map_sha256': cannot check the pinned map: map 'nowhere.bt': file not found"));
}
