// safewalk-listen — prints the plans published on safewalk/plan as JSON
// lines, one object per plan with every field (like `ros2 topic echo`).
//
//   safewalk-listen [--domain N] [--robot-id ID] [--count K] [--timeout SEC] [--qos FILE]
//                   [--security DIR/listen]
//
// Exit status: 0 after K plans (--count), at SIGINT/SIGTERM, or at the end of
// --timeout when no --count was asked; 2 when --timeout ends before K plans;
// 1 when the DDS entities cannot be created.
#include "safewalk/client/json.hpp"
#include "safewalk/client/node.hpp"

#include "safewalk/cli.hpp"

#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>

namespace {

int listen(int domain, const std::string& robot_id, long count, double timeout_s,
           const safewalk::client::NodeOptions& node_options) {
  const sigset_t stop_signals = safewalk::cli::block_stop_signals();
  safewalk::client::Node node(domain, node_options);
  safewalk::client::Reader<safewalk::WalkPlan> plans(node);

  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration_cast<clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  long printed = 0;
  while (count <= 0 || printed < count) {
    if (safewalk::cli::stop_requested(stop_signals)) return 0;
    if (timeout_s > 0 && clock::now() >= deadline) {
      if (count <= 0) return 0;
      std::cerr << "safewalk-listen: timeout after " << timeout_s << " s: received " << printed << " of "
                << count << " plans\n";
      return 2;
    }
    auto plan = plans.wait_for_sample(std::chrono::milliseconds(50));
    if (!plan) continue;
    if (!robot_id.empty() && plan->robot_id() != robot_id) continue;
    std::cout << safewalk::client::to_json(*plan).dump(-1, ' ', false,
                                                      nlohmann::json::error_handler_t::replace)
              << '\n'
              << std::flush;
    ++printed;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"safewalk-listen: print the plans of safewalk/plan as JSON lines"};
  int domain = 0;
  std::string robot_id;
  long count = 0;
  double timeout_s = 0.0;
  safewalk::client::NodeOptions node_options;
  app.add_option("--domain", domain, "DDS domain id (0..232)")->capture_default_str();
  app.add_option("--robot-id", robot_id, "only plans of this robot (default: all)");
  app.add_option("--count", count, "exit after this many plans (0: no limit)")->capture_default_str();
  app.add_option("--timeout", timeout_s, "give up after this many seconds (0: no limit)")
      ->capture_default_str();
  app.add_option("--qos", node_options.qos_file,
                 "QoS profile XML (default: $SAFEWALK_QOS_FILE, else the data directory's qos.xml)");
  app.add_option("--security", node_options.security_dir,
                 "DDS Security role folder of scripts/security-setup (DIR/listen; docs/security.md)");
  safewalk::cli::add_version_flag(app, "safewalk-listen");
  if (const auto done = safewalk::cli::parse(app, argc, argv)) return *done;
  try {
    node_options.robot_id = robot_id;
    return listen(domain, robot_id, count, timeout_s, node_options);
  } catch (const std::exception& e) {
    std::cerr << "safewalk-listen: " << e.what() << '\n';
    return 1;
  }
}
