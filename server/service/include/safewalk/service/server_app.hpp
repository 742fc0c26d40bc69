// safewalk::service — the DDS node behind safewalk-server.
//
// Subscribes to safewalk/robot_state, safewalk/goal and safewalk/crowd,
// answers every RobotState of its robot id with exactly one WalkPlan on
// safewalk/plan (state_seq = the state's seq, seq increasing from 1), planned
// with the latest goal and crowd received before that state. Samples of other
// robot ids are ignored.
//
// Threading: the DDS listeners only queue the samples (in arrival order, one
// queue for the three topics, so a goal or crowd received before a state is
// applied before it); run() plans on the calling thread, in order, and never
// drops a state. A goal or crowd still waiting in the queue is replaced by a
// newer one of the same topic (latest wins, which is what the planner would
// keep anyway); states are never merged.
//
// Bad input never stops the service: the planner answers PLAN_INVALID_INPUT
// naming the field and keeps its previous goal/crowd; a wire enum outside the
// IDL is refused here the same way (InvalidMessage).
//
// What it says (on `ServerOptions::log`, stderr for safewalk-server): one
// banner line when the DDS entities exist; one line per refused input (at
// most kMaxRefusalLines per statistics period, the rest counted); every
// `stats_period` seconds (and when run() returns) a statistics line when
// anything happened, and a ServerDiagnostics sample on safewalk/diagnostics
// in any case.
#pragma once

#include "safewalk/planner/config.hpp"

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>

namespace safewalk::service {

struct ServerOptions {
  std::string config_file;        ///< planner YAML; empty = default_config_file()
  int domain_id = 0;              ///< DDS domain, 0..232
  std::string robot_id = "robot"; ///< the robot this server plans for
  std::string strategy;           ///< overrides the config's strategy when not empty
  std::string map_file;           ///< overrides the config's map when not empty
  std::string qos_file;           ///< empty = client::resolve_qos_file() rules
  std::string security_dir;       ///< DDS Security role folder (docs/security.md); empty = none
  double stats_period = 5.0;      ///< s between statistics (line and diagnostics); 0 = none
  std::ostream* log = nullptr;    ///< banner, refusals, statistics; nullptr = silent
};

/// Refused-input lines printed per statistics period; more are counted only.
inline constexpr int kMaxRefusalLines = 20;

/// The data directory's server.yaml (safewalk::paths::server_config_file()).
const char* default_config_file();

/// Loads the configuration of `options` (config file, then the --strategy and
/// --map overrides) and validates it. Throws planner::ConfigError.
planner::PlannerConfig load_server_config(const ServerOptions& options);

class ServerApp {
 public:
  /// Loads the configuration and the map, creates the planner and the DDS
  /// entities. Throws planner::ConfigError (config, strategy, map) or
  /// client::DdsError (participant, topics, endpoints), one-line messages.
  explicit ServerApp(const ServerOptions& options);
  ~ServerApp();
  ServerApp(const ServerApp&) = delete;
  ServerApp& operator=(const ServerApp&) = delete;

  /// Plans and publishes until stop(); returns then (queued states dropped).
  void run();
  /// Makes run() return; callable from any thread, any number of times.
  void stop();

  /// Plans published so far.
  std::uint64_t plans_published() const;
  /// The one-line start banner: version, domain, robot id, strategy, map,
  /// config and QoS files, wire version (also written to `log` at start).
  const std::string& banner() const;
  const planner::PlannerConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace safewalk::service
