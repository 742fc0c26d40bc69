// safewalk::service — the DDS node behind safewalk-server.
//
// Subscribes to safewalk/robot_state, safewalk/goal and safewalk/crowd,
// answers the newest RobotState of its robot id with one WalkPlan on
// safewalk/plan (state_seq = the state's seq, seq increasing from 1), planned
// with the latest goal and crowd received before that state. Samples of other
// robot ids are ignored.
//
// Threading: the DDS listeners only put the samples in a bounded inbox (the
// newest state, and the latest goal and crowd received before and after it,
// so a goal or crowd received before a state is applied before it); run()
// plans on the calling thread. A state still waiting when a newer one
// arrives is skipped (counted): the robot gets a plan for its latest state,
// not for a backlog. A goal or crowd still waiting is replaced by a newer one
// (latest wins, which is what the planner would keep anyway).
//
// States and crowds are planned from one DDS writer per topic, the first
// that writes; another writer's samples are refused (reported once, counted,
// noted on every plan) until the first is gone (unmatched, or silent for
// robot_timeout). A robot silent for robot_timeout, whose state writer
// leaves, or whose seq or stamp goes back ends its session: the planner is
// reset (warm start, last plan, goal and crowd forgotten; the goal kept
// with keep_goal), and its next state begins a new session.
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
  double robot_timeout = 2.0;     ///< s without a state that end the robot's session; 0 = never
  bool keep_goal = false;         ///< the goal in force outlives the robot's session
  std::ostream* log = nullptr;    ///< banner, refusals, statistics; nullptr = silent
};

/// Refused-input lines printed per statistics period; more are counted only.
inline constexpr int kMaxRefusalLines = 20;

/// The data directory's server.yaml (safewalk::paths::server_config_file()).
const char* default_config_file();

/// Loads the configuration of `options` (config file, then the --strategy and
/// --map overrides) and validates it. Throws planner::ConfigError. `pin`:
/// whether a pinned map is hashed now (Check: --print-config) or left to the
/// map's loading (Defer: ServerApp, which hashes the bytes it parses, once).
planner::PlannerConfig load_server_config(const ServerOptions& options,
                                          planner::MapPin pin = planner::MapPin::Check);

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
