// safewalk-server — the planning service on DDS (see server_app.hpp).
//
//   safewalk-server [--config FILE] [--domain N] [--robot-id ID] [--strategy NAME]
//                   [--map FILE] [--qos FILE] [--security DIR/server] [--stats-period SEC]
//                   [--robot-timeout SEC] [--keep-goal] [--print-config]
//
// Runs until SIGINT/SIGTERM, then exits 0. Any start-up failure (config,
// strategy, map, DDS) is one line on stderr and exit status 1; a usage error
// exits 2. While it runs it writes on stderr a start banner, a line per
// refused input and a statistics line every --stats-period seconds.
#include "safewalk/service/server_app.hpp"

#include "safewalk/cli.hpp"

#include <csignal>
#include <iostream>
#include <pthread.h>
#include <thread>

int main(int argc, char** argv) {
  CLI::App cli{"safewalk-server: walking MPC for a biped robot in a crowd, over DDS"};
  safewalk::service::ServerOptions options;
  cli.add_option("--config", options.config_file, "planner YAML")
      ->default_str(safewalk::service::default_config_file());
  cli.add_option("--domain", options.domain_id, "DDS domain id (0..232)")->capture_default_str();
  cli.add_option("--robot-id", options.robot_id, "robot to plan for")->capture_default_str();
  cli.add_option("--strategy", options.strategy,
                 "emergency_stop | deferrable_stop | mitigation | mitigation_relaxed | collision_first "
                 "(default: the config's)");
  cli.add_option("--map", options.map_file, "OctoMap of static obstacles (default: the config's)");
  cli.add_option("--qos", options.qos_file, "QoS profile XML (default: $SAFEWALK_QOS_FILE, else the data directory's qos.xml)");
  cli.add_option("--security", options.security_dir,
                 "DDS Security role folder of scripts/security-setup (DIR/server; docs/security.md)");
  cli.add_option("--stats-period", options.stats_period,
                 "seconds between statistics (stderr line and safewalk/diagnostics); 0 = none")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  cli.add_option("--robot-timeout", options.robot_timeout,
                 "seconds without a state after which the robot's session ends (warm start, last plan, goal and "
                 "crowd forgotten); 0 = never")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  cli.add_flag("--keep-goal", options.keep_goal, "keep the goal in force when the robot's session ends");
  bool print_config = false;
  cli.add_flag("--print-config", print_config,
               "print the effective configuration (the config file with --strategy and --map applied) as YAML "
               "and exit");
  safewalk::cli::add_version_flag(cli, "safewalk-server");
  if (const auto done = safewalk::cli::parse(cli, argc, argv)) return *done;

  // SIGINT/SIGTERM are blocked in every thread (DDS threads inherit the mask)
  // and taken by one thread that stops the application.
  const sigset_t stop_signals = safewalk::cli::block_stop_signals();

  options.log = &std::cerr;
  if (print_config) {
    try {
      std::cout << safewalk::planner::to_yaml(safewalk::service::load_server_config(options));
    } catch (const std::exception& e) {
      std::cerr << "safewalk-server: " << e.what() << '\n';
      return safewalk::cli::kExitContent;
    }
    return 0;
  }

  try {
    safewalk::service::ServerApp app(options);
    std::thread signal_thread([&] {
      int signal = 0;
      sigwait(&stop_signals, &signal);
      app.stop();
    });
    try {
      app.run();
    } catch (...) {
      pthread_kill(signal_thread.native_handle(), SIGTERM);  // wake it, then rethrow
      signal_thread.join();
      throw;
    }
    signal_thread.join();
  } catch (const std::exception& e) {
    std::cerr << "safewalk-server: " << e.what() << '\n';
    return safewalk::cli::kExitContent;
  }
  return 0;
}
