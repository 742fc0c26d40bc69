// safewalk-sim — the simulated robot over DDS: publishes its goal, then each
// period the crowd observation and its state, applies the first jerk of the
// plan answering it for tau, moves the crowd, detects failures, logs.
//
//   safewalk-sim --scenario config/scenarios/demo.yaml [--domain N] [--robot-id ID]
//                [--duration SEC] [--seed S] [--log FILE] [--realtime] [--config FILE]
//                [--log-plan-samples N] [--silence-timeout SEC]
//   safewalk-sim --scenario config/scenarios/corridor.yaml --print-map
//
// A scenario with a map (`map: corridor`): the map is resolved from the
// scenario's folder and loaded before anything else (a missing or corrupt map
// is an error); wall contact of the body cylinder is a failure; with --log,
// the map's xy footprint is written next to the log (LOG.map.json) for
// scripts/plot_run.py and scripts/check_runlog.py. The server must plan with
// the same map (safewalk-server --map "$(safewalk-sim --scenario S --print-map)"):
// a server without it is detected from its plans and is an error.
// --print-map prints the resolved map file (nothing when the scenario has
// none) and exits. --print-scenario prints the resolved scenario as one JSON
// object and exits (for programs without a YAML reader, e.g.
// examples/json/walk.py): {"name", "file", "duration", "seed", "tau",
// "map" (the resolved file, "" when none), "start" (the first RobotState in
// safewalk-listen's schema), "goals": [{"t", "goal": WalkGoal}] (with the
// seqs the sim gives them), "perception": {"range", "position_uncertainty",
// "velocity_uncertainty"}, "people": [Person] (everybody at t = 0, radius
// resolved, walking at constant velocity)}; --config, --duration, --seed and
// --robot-id apply.
//
// Exit status 0 when the run completes, whatever happened to the robot (the
// outcome is in the summary and the log); 1 on errors (bad scenario, map or
// configuration, no planner found, a planner without the scenario's map, DDS
// failure, interrupted), one line on stderr.
#include "dds_driver.hpp"

#include "safewalk/planner/config.hpp"
#include "safewalk/sim/evaluation.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/scenario.hpp"
#include "safewalk/sim/stats.hpp"
#include "safewalk/sim/world.hpp"

#include "safewalk/cli.hpp"
#include "safewalk/client/convert.hpp"
#include "safewalk/client/json.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <pthread.h>
#include <thread>

namespace {

using namespace safewalk;

struct SimOptions {
  std::string scenario_file;
  std::string config_file = sim::default_config_file();
  std::string log_file;
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  int logged_plan_samples = 3;
  sim::DdsDriverOptions dds;
};

// The application object: loads everything in its constructor, runs once.
class SimApp {
 public:
  /// `stop` makes a running run() end (it is polled while waiting for plans).
  SimApp(const SimOptions& o, const std::atomic<bool>& stop) : options_(o), stop_(stop) {
    scenario_ = sim::load_scenario(o.scenario_file);
    if (o.duration) scenario_.duration = *o.duration;
    if (o.seed) {
      scenario_.seed = *o.seed;
      if (scenario_.generator) scenario_.generator->seed = *o.seed;
    }
    config_ = o.config_file.empty() ? planner::PlannerConfig{} : planner::load_config(o.config_file);
    if (!o.log_file.empty()) {
      const auto parent = std::filesystem::path(o.log_file).parent_path();
      if (!parent.empty()) std::filesystem::create_directories(parent);
      log_.open(o.log_file);
      if (!log_) throw std::runtime_error(o.log_file + ": cannot write the log");
    }
    sim::DdsDriverOptions dds = o.dds;
    dds.tau = config_.mpc.tau;
    world_ = std::make_unique<sim::World>(scenario_, config_, world_options());  // loads the map
    if (world_->map() && !o.log_file.empty()) sim::write_map_sidecar(*world_->map(), o.log_file);
    driver_ = std::make_unique<sim::DdsDriver>(dds, stop_);
  }

  sim::RunResult run() {
    std::unique_ptr<sim::RunLogWriter> writer;
    if (log_.is_open()) writer = std::make_unique<sim::RunLogWriter>(log_);
    return world_->run(*driver_, writer.get());
  }
  bool stopped() const { return stop_; }
  const sim::Scenario& scenario() const { return scenario_; }

 private:
  sim::WorldOptions world_options() const {
    sim::WorldOptions w;
    // The strategy of the sim's configuration; the server's own is in every
    // step line ("plan_strategy").
    w.strategy = planner::to_string(config_.strategy);
    w.logged_plan_samples = options_.logged_plan_samples;
    return w;
  }

  SimOptions options_;
  sim::Scenario scenario_;
  planner::PlannerConfig config_;
  std::ofstream log_;
  const std::atomic<bool>& stop_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::DdsDriver> driver_;
};

void print_summary(const sim::Scenario& s, const sim::RunResult& r, const std::string& log) {
  std::printf("scenario %s: %s", s.name.c_str(), sim::to_string(r.outcome));
  if (r.failed()) std::printf(" (%s at t = %.1f s: %s)", sim::to_string(r.failure), r.failure_time,
                              r.failure_detail.c_str());
  std::printf("\n  %.1f s simulated, distance %.2f m", r.end_time, r.distance);
  if (r.mean_speed_after_3s) std::printf(", mean speed after 3 s %.3f m/s", *r.mean_speed_after_3s);
  std::printf("\n  states sent %llu, plans received %llu (stale periods %llu), alarms %d",
              static_cast<unsigned long long>(r.states_sent),
              static_cast<unsigned long long>(r.plans_received),
              static_cast<unsigned long long>(r.plans_stale), r.alarms);
  if (r.planner_lost > 0) std::printf(", planner lost %d times", r.planner_lost);
  if (r.max_period_lateness_ms > 0)
    std::printf("\n  periods overrun %llu, latest period start %.1f ms",
                static_cast<unsigned long long>(r.period_overruns), r.max_period_lateness_ms);
  if (r.goal_reached_time >= 0) std::printf(", goal reached at %.1f s", r.goal_reached_time);
  if (r.min_obstacle_clearance) std::printf("\n  smallest obstacle clearance %.3f m", *r.min_obstacle_clearance);
  const auto ts = sim::time_stats(r.solve_ms);
  const auto ws = sim::time_stats(r.wait_ms);
  if (ts.count)
    std::printf("\n  solve ms p50 %.2f p99 %.2f max %.2f; round trip ms p50 %.2f max %.2f", ts.p50,
                ts.p99, ts.max, ws.p50, ws.max);
  if (!log.empty()) std::printf("\n  log %s", log.c_str());
  std::printf("\n");
}

// SIGINT and SIGTERM blocked in every thread (the DDS threads, started
// later, inherit the mask) and waited for by one watcher thread: the first
// sets `stop`, which a running World::run polls while it waits for plans.
class SignalWatch {
 public:
  static constexpr long kPollNs = 50L * 1000 * 1000;  // how often the watcher checks for its end

  explicit SignalWatch(std::atomic<bool>& stop) : signals_(safewalk::cli::block_stop_signals()) {
    thread_ = std::thread([this, &stop] {
      while (!done_)
        if (safewalk::cli::stop_requested(signals_, timespec{0, kPollNs})) stop = true;
    });
  }
  ~SignalWatch() {
    done_ = true;
    thread_.join();
  }
  SignalWatch(const SignalWatch&) = delete;
  SignalWatch& operator=(const SignalWatch&) = delete;

 private:
  sigset_t signals_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

// The command line: the run's options, --duration / --seed overrides, --print-map.
struct CommandLine {
  SimOptions options;
  double duration = 0.0;
  std::uint64_t seed = 0;
  CLI::Option* duration_option = nullptr;
  CLI::Option* seed_option = nullptr;
  bool print_map = false;
  bool print_scenario = false;
};

void add_options(CLI::App& cli, CommandLine& c) {
  SimOptions& o = c.options;
  cli.add_option("--scenario", o.scenario_file, "scenario YAML (config/scenarios/*.yaml)")->required();
  cli.add_option("--domain", o.dds.domain_id, "DDS domain id (0..232)")->capture_default_str();
  cli.add_option("--robot-id", o.dds.robot_id, "robot id (DDS key)")->capture_default_str();
  c.duration_option = cli.add_option("--duration", c.duration, "override the scenario's duration, s");
  c.seed_option = cli.add_option("--seed", c.seed, "override the scenario's seed (and its crowd generator's)");
  cli.add_option("--log", o.log_file, "run log to write (JSON Lines)");
  cli.add_flag("--realtime", o.dds.realtime,
               "run at 1/tau Hz wall clock; when a plan is late, follow the last plan's stopping continuation");
  cli.add_option("--config", o.config_file, "robot/planner YAML (robot parameters, tau)")->capture_default_str();
  cli.add_option("--timeout", o.dds.plan_timeout,
                 "s without a plan before 'planner silent' (lockstep; --realtime: the first plan)")
      ->capture_default_str();
  cli.add_option("--silence-timeout", o.dds.silence_timeout,
                 "--realtime: s without any plan before the planner is lost (event planner_lost; the robot "
                 "follows the last plan's continuation to rest and resumes with the next plan)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  cli.add_option("--discovery-timeout", o.dds.discovery_timeout, "s to find the planner")->capture_default_str();
  cli.add_option("--qos", o.dds.qos_file, "QoS profile XML (default: $SAFEWALK_QOS_FILE, else the data directory's qos.xml)");
  cli.add_option("--security", o.dds.security_dir,
                 "DDS Security role folder of scripts/security-setup (DIR/sim; docs/security.md)");
  cli.add_option("--log-plan-samples", o.logged_plan_samples, "plan samples copied into each step line (-1: all)")
      ->capture_default_str()
      ->check(CLI::Range(-1, 1000));
  cli.add_flag("--print-map", c.print_map, "print the scenario's map file (resolved; nothing if none) and exit");
  cli.add_flag("--print-scenario", c.print_scenario, "print the resolved scenario as one JSON object and exit");
}

int print_map(const std::string& scenario_file) {
  try {
    const std::string map = sim::resolve_scenario_map(sim::load_scenario(scenario_file));
    if (!map.empty()) std::printf("%s\n", map.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "safewalk-sim: %s\n", e.what());
    return 1;
  }
}

int print_scenario(const SimOptions& o) {
  try {
    sim::Scenario s = sim::load_scenario(o.scenario_file);
    if (o.duration) s.duration = *o.duration;
    if (o.seed) {
      s.seed = *o.seed;
      if (s.generator) s.generator->seed = *o.seed;
    }
    const planner::PlannerConfig config =
        o.config_file.empty() ? planner::PlannerConfig{} : planner::load_config(o.config_file);
    const std::string& id = o.dds.robot_id;
    planner::RobotState start;
    start.com = s.start_com.position;
    start.com_velocity = s.start_com.velocity;
    start.com_acceleration = s.start_com.acceleration;
    start.support = s.start_support;
    start.support.start_time = 0.0 - s.start_step_elapsed;  // as sim::RobotPlant sets it at t = 0
    start.step_elapsed = s.start_step_elapsed;
    nlohmann::json goals = nlohmann::json::array();
    std::uint64_t goal_seq = 0;
    for (const auto& timed : s.goals) {
      planner::WalkGoal goal = timed.goal;
      goal.seq = ++goal_seq;  // as the sim numbers them
      goals.push_back({{"t", timed.time}, {"goal", client::to_json(client::to_wire(goal, id))}});
    }
    planner::CrowdObservation crowd;
    crowd.people = sim::initial_crowd(s);
    for (auto& p : crowd.people)
      if (p.radius <= 0.0) p.radius = config.robot.person_radius;  // as the sim's world resolves them
    const nlohmann::json people = client::to_json(client::to_wire(crowd, id))["people"];
    const nlohmann::json out = {
        {"name", s.name},
        {"file", s.file},
        {"duration", s.duration},
        {"seed", s.seed},
        {"tau", config.mpc.tau},
        {"map", sim::resolve_scenario_map(s)},
        {"start", client::to_json(client::to_wire(start, id))},
        {"goals", goals},
        {"perception",
         {{"range", s.perception.range},
          {"position_uncertainty", s.perception.position_uncertainty},
          {"velocity_uncertainty", s.perception.velocity_uncertainty}}},
        {"people", people}};
    std::printf("%s\n", out.dump().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "safewalk-sim: %s\n", e.what());
    return 1;
  }
}

int simulate(const SimOptions& o) {
  std::atomic<bool> stop{false};
  const SignalWatch signals(stop);
  try {
    SimApp app(o, stop);
    const sim::RunResult r = app.run();
    if (app.stopped()) throw std::runtime_error("interrupted by a signal");
    print_summary(app.scenario(), r, o.log_file);
    if (r.failure == sim::FailureKind::PlannerWithoutMap) throw std::runtime_error(r.failure_detail);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "safewalk-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"safewalk-sim: a simulated biped robot and crowd, planned by safewalk-server over DDS"};
  CommandLine c;
  add_options(cli, c);
  safewalk::cli::add_version_flag(cli, "safewalk-sim");
  if (const auto done = safewalk::cli::parse(cli, argc, argv)) return *done;
  if (c.print_map) return print_map(c.options.scenario_file);
  if (*c.duration_option) c.options.duration = c.duration;
  if (*c.seed_option) c.options.seed = c.seed;
  if (c.print_scenario) return print_scenario(c.options);
  return simulate(c.options);
}
