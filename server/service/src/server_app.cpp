// safewalk::service — ServerApp: DDS listeners queue, run() plans.
#include "safewalk/service/server_app.hpp"

#include "inbox.hpp"

#include "safewalk/client/convert.hpp"
#include "safewalk/client/node.hpp"
#include "safewalk/planner/planner.hpp"
#include "safewalk/planner/stats.hpp"

#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/paths/data_dir.hpp"
#include "safewalk/version.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <optional>
#include <ostream>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

namespace safewalk::service {

const char* default_config_file() { return paths::server_config_file(); }

planner::PlannerConfig load_server_config(const ServerOptions& options, planner::MapPin pin) {
  const std::string file = options.config_file.empty() ? default_config_file() : options.config_file;
  // --map replaces the map, not the pin: the config's pinned map is checked
  // here (the only time it is hashed) and the --map file loads unpinned.
  const bool map_replaced = !options.map_file.empty();
  planner::PlannerConfig config = planner::load_config(file, map_replaced ? planner::MapPin::Check : pin);
  if (!options.strategy.empty()) config.strategy = planner::parse_strategy(options.strategy);
  try {
    // --map is looked up from the current directory, the config's map from
    // the config file's folder (then the map search path of resolve_map_path).
    if (map_replaced) {
      config.map_file = obstacles::resolve_map_path(options.map_file);
      config.map_sha256.clear();
    } else if (!config.map_file.empty()) {
      config.map_file =
          obstacles::resolve_map_path(config.map_file, std::filesystem::path(file).parent_path().string());
    }
  } catch (const obstacles::MapError& e) {
    throw planner::ConfigError(e.what());
  }
  if (const std::string problem = config.validate(); !problem.empty()) {
    throw planner::ConfigError("config '" + file + "': " + problem);
  }
  return config;
}

namespace {

// The static map named by the configuration (none when empty); the body
// cylinder of the map is the planner's (robot.body_height).
std::shared_ptr<const obstacles::ObstacleMap> load_obstacles(const planner::PlannerConfig& config) {
  if (config.map_file.empty()) return nullptr;
  obstacles::MapOptions options;
  options.body_height = config.robot.body_height;
  options.sha256 = config.map_sha256;  // checked on the very bytes parsed
  try {
    return obstacles::load_map(config.map_file, options);
  } catch (const obstacles::MapError& e) {
    throw planner::ConfigError(e.what());
  } catch (const std::invalid_argument& e) {
    throw planner::ConfigError("map '" + config.map_file + "': " + e.what());
  }
}

constexpr double kStampEpsilon = 1e-9;  // s: a stamp this much before the previous one went back

// What the server has done since it started (ServerDiagnostics' counters).
struct Counters {
  std::uint64_t states = 0, states_refused = 0;
  std::uint64_t goals = 0, goals_refused = 0;
  std::uint64_t crowds = 0, crowds_refused = 0;
  std::uint64_t solver_failures = 0;
  std::uint64_t sessions = 0;
  bool operator==(const Counters& o) const {
    return states == o.states && states_refused == o.states_refused && goals == o.goals &&
           goals_refused == o.goals_refused && crowds == o.crowds && crowds_refused == o.crowds_refused &&
           solver_failures == o.solver_failures && sessions == o.sessions;
  }
};

}  // namespace

struct ServerApp::Impl {
  ServerOptions options;
  planner::PlannerConfig config;
  std::unique_ptr<planner::Planner> planner;

  // Filled by the DDS listener threads, under `mutex`: the bounded inbox,
  // the owners of the robot's states and crowds, and what the planning
  // thread is to report or do about them.
  std::mutex mutex;
  std::condition_variable changed;
  Inbox inbox;
  bool stopping = false;
  std::unique_ptr<WriterGate> state_gate, crowd_gate;
  struct Conflict {
    const char* what;                           // "states" or "crowds"
    WriterId owner, intruder;
    std::optional<safewalk::RobotState> state;  // the intruder's first state, answered with a refusal
  };
  std::optional<Conflict> state_conflict, crowd_conflict;  // started since the planning thread last looked
  bool state_owner_unmatched = false;           // the robot's state writer left: its session ends

  // Sessions (planning thread): a session begins with the robot's first
  // state and ends when it is silent for --robot-timeout, its writer leaves,
  // or its seq or stamp goes back.
  bool in_session = false;
  std::uint64_t session_seq = 0;
  double session_stamp = 0.0;
  SteadyClock::time_point last_state_time;
  std::optional<safewalk::WalkGoal> accepted_goal;  // the goal in force (kept across sessions with --keep-goal)
  // The latest goal and crowd, when received after the last state planned:
  // a state that restarts the robot's session gets them again.
  std::optional<safewalk::WalkGoal> goal_since_state;
  bool crowd_since_state = false;

  // Worker-thread state (run() only).
  std::uint64_t plan_seq = 0;
  std::atomic<std::uint64_t> published{0};
  planner::CrowdObservation crowd;
  planner::Plan invalid;
  safewalk::WalkPlan wire_plan;

  // Reporting (run() only, but for the banner).
  std::string banner;
  SteadyClock::time_point started = SteadyClock::now();
  SteadyClock::time_point window_start = started;
  std::vector<double> window_solve_ms;  // solve times of the plans of this period
  Counters counters, reported;          // now, and at the last statistics line
  std::uint64_t reported_skipped = 0, reported_states_skipped = 0, reported_second_writer = 0;
  int refusal_lines = 0;                // printed this period
  std::uint64_t refusals_unprinted = 0; // beyond kMaxRefusalLines this period
  planner::PlanStatus last_status = planner::PlanStatus::NoGoal;
  std::string last_message;
  std::uint64_t diagnostics_seq = 0;
  safewalk::ServerDiagnostics diagnostics;

  // DDS last: destroyed first, so no listener runs into a dead queue.
  std::unique_ptr<client::Node> node;
  std::unique_ptr<client::Writer<safewalk::WalkPlan>> plans;
  std::unique_ptr<client::Writer<safewalk::ServerDiagnostics>> diagnostics_writer;
  std::unique_ptr<client::Reader<safewalk::WalkGoal>> goals;
  std::unique_ptr<SourcedReader<safewalk::CrowdObservation>> crowds;
  std::unique_ptr<SourcedReader<safewalk::RobotState>> states;

  void push(safewalk::WalkGoal&& goal) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      inbox.put(std::move(goal));
    }
    changed.notify_one();
  }

  // A state or crowd of the robot from `writer`: into the inbox when that
  // writer owns the topic, else refused (a conflict is reported once).
  template <class T>
  void push(T&& sample, const WriterId& writer, WriterGate& gate, std::optional<Conflict>& conflict,
            const char* what) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      const WriterGate::Verdict verdict = gate.admit(writer, SteadyClock::now());
      if (verdict == WriterGate::Verdict::Owner) {
        inbox.put(std::move(sample));
      } else if (verdict == WriterGate::Verdict::IntruderStarted) {
        conflict = Conflict{what, *gate.owner(), writer, std::nullopt};
        if constexpr (std::is_same_v<T, safewalk::RobotState>) conflict->state = std::move(sample);
      } else {
        return;  // counted by the gate; nothing for the planning thread
      }
    }
    changed.notify_one();
  }

  void unmatched(const WriterId& writer, WriterGate& gate, bool states_writer) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!gate.unmatched(writer) || !states_writer) return;
      state_owner_unmatched = true;
    }
    changed.notify_one();
  }

  // The robot's session ends: the planner forgets its warm start, last plan,
  // goal and crowd (the goal in force is given again with --keep-goal).
  void end_session(const std::string& why) {
    if (!in_session) return;
    in_session = false;
    planner->reset();
    const bool keep = options.keep_goal && accepted_goal;
    if (keep) planner->set_goal(client::from_wire(*accepted_goal));
    else accepted_goal.reset();
    if (options.log)
      *options.log << "safewalk-server: robot '" << options.robot_id << "' " << why
                   << ": session ended; warm start, last plan and crowd forgotten, goal "
                   << (keep ? "kept (--keep-goal)" : "forgotten") << std::endl;
  }

  // A state that goes back (seq or stamp) begins a new session.
  void begin_session_for(const safewalk::RobotState& state) {
    if (in_session && (state.seq() < session_seq || state.stamp() < session_stamp - kStampEpsilon)) {
      std::ostringstream why;
      why << "restarted (seq " << state.seq() << " after " << session_seq << ", stamp " << state.stamp()
          << " after " << session_stamp << ")";
      end_session(why.str());
      // What arrived since the old session's last state is the new session's.
      if (goal_since_state) apply(*goal_since_state);
      if (crowd_since_state) planner->set_crowd(crowd);
    }
    if (!in_session) ++counters.sessions;
    in_session = true;
    session_seq = state.seq();
    session_stamp = state.stamp();
    last_state_time = SteadyClock::now();
  }

  // Two writers of the robot's states or crowds: one line, and the
  // intruder's first state answered with PLAN_INVALID_INPUT naming both.
  void report_conflict(const Conflict& c) {
    std::ostringstream m;
    m << "two writers of robot '" << options.robot_id << "' " << c.what << ": writer " << to_string(c.intruder)
      << " refused, planning from writer " << to_string(c.owner) << " (the first)";
    if (options.log) *options.log << "safewalk-server: " << m.str() << std::endl;
    if (!c.state) return;
    client::to_wire(invalid_plan(*c.state, m.str()), options.robot_id, ++plan_seq, wire_plan);
    plans->write(wire_plan);
    ++published;
  }

  // While another writer writes the robot's states or crowds, every plan says so.
  std::string conflict_note() {
    std::lock_guard<std::mutex> lock(mutex);
    const auto now = SteadyClock::now();
    std::string note;
    for (const auto& [gate, what] : {std::pair{state_gate.get(), "states"}, std::pair{crowd_gate.get(), "crowds"}}) {
      if (!gate->in_conflict(now)) continue;
      note += (note.empty() ? "" : "; ") + std::string("two writers of robot '") + options.robot_id + "' " + what +
              ": writer " + to_string(gate->intruder()) + " refused";
    }
    return note;
  }

  // One line per refused input, kMaxRefusalLines per statistics period.
  void refused(const char* what, std::uint64_t seq, const std::string& why) {
    if (!options.log) return;
    if (refusal_lines >= kMaxRefusalLines) {
      ++refusals_unprinted;
      return;
    }
    ++refusal_lines;
    *options.log << "safewalk-server: refused " << what << " seq " << seq << ": " << why << std::endl;
  }

  void handle(const safewalk::WalkGoal& goal) {
    ++counters.goals;
    goal_since_state = goal;
    const std::string why = apply(goal);
    if (why.empty()) return;
    ++counters.goals_refused;
    refused("goal", goal.seq(), why + " (previous goal kept)");
  }

  // Gives the planner the goal; "" when accepted, else why not.
  std::string apply(const safewalk::WalkGoal& goal) {
    std::string why;
    try {
      why = planner->set_goal(client::from_wire(goal));  // a refusal is reported by the plans
    } catch (const client::InvalidMessage& e) {
      why = e.what();
      planner->refuse_goal(goal.seq(), why);
    }
    if (why.empty()) accepted_goal = goal;
    return why;
  }

  void handle(const safewalk::CrowdObservation& observation) {
    ++counters.crowds;
    crowd_since_state = true;
    client::from_wire(observation, crowd);
    if (const std::string why = planner->set_crowd(crowd); !why.empty()) {
      ++counters.crowds_refused;
      refused("crowd", observation.seq(), why + " (previous observation kept)");
    }
  }

  const planner::Plan& invalid_plan(const safewalk::RobotState& state, const std::string& why) {
    invalid = planner::Plan();
    invalid.state_seq = state.seq();
    invalid.stamp = state.stamp();
    invalid.status = planner::PlanStatus::InvalidInput;
    invalid.message = why;
    invalid.strategy = planner::to_string(config.strategy);
    invalid.tau = config.mpc.tau;
    return invalid;
  }

  void handle(const safewalk::RobotState& state) {
    goal_since_state.reset();
    crowd_since_state = false;
    const planner::Plan* plan = nullptr;
    try {
      plan = &planner->plan(client::from_wire(state));
    } catch (const client::InvalidMessage& e) {
      plan = &invalid_plan(state, e.what());
    } catch (const std::exception& e) {
      // A planner defect must not take the service down: the robot is told.
      plan = &invalid_plan(state, std::string("planner error: ") + e.what());
      invalid.status = planner::PlanStatus::SolverFailure;
    }
    ++counters.states;
    // A state the planner could not plan from gets no samples; a plan that
    // only reports a refused goal or crowd has them.
    if (plan->status == planner::PlanStatus::InvalidInput && plan->samples.empty()) {
      ++counters.states_refused;
      refused("state", state.seq(), plan->message);
    }
    if (plan->status == planner::PlanStatus::SolverFailure) ++counters.solver_failures;
    window_solve_ms.push_back(plan->stats.solve_ms);
    last_status = plan->status;
    last_message = plan->message;
    client::to_wire(*plan, options.robot_id, ++plan_seq, wire_plan);
    if (const std::string note = conflict_note(); !note.empty())
      wire_plan.message(wire_plan.message().empty() ? note : wire_plan.message() + "; " + note);
    plans->write(wire_plan);
    ++published;
  }

  // The statistics of the period that ends now: a ServerDiagnostics sample,
  // and a line on the log when anything happened since the last line.
  void report(SteadyClock::time_point now) {
    std::uint64_t skipped_now, states_skipped, second_writer;
    {
      std::lock_guard<std::mutex> lock(mutex);
      skipped_now = inbox.inputs_skipped();
      states_skipped = inbox.states_skipped();
      second_writer = state_gate->refused() + crowd_gate->refused();
    }
    const double window = std::chrono::duration<double>(now - window_start).count();
    const std::size_t window_plans = window_solve_ms.size();
    const planner::TimeStats solve = planner::time_stats(window_solve_ms);
    const double p50 = solve.p50, p99 = solve.p99, max = solve.max;
    safewalk::ServerDiagnostics& d = diagnostics;
    d.robot_id(options.robot_id);
    d.seq(++diagnostics_seq);
    d.version(kVersion);
    d.wire_version(safewalk::WIRE_VERSION);
    d.strategy(planner::to_string(config.strategy));
    d.uptime(std::chrono::duration<double>(now - started).count());
    d.plans(published.load());
    d.states(counters.states);
    d.states_refused(counters.states_refused);
    d.goals(counters.goals);
    d.goals_refused(counters.goals_refused);
    d.crowds(counters.crowds);
    d.crowds_refused(counters.crowds_refused);
    d.inputs_skipped(skipped_now);
    d.solver_failures(counters.solver_failures);
    d.window(window);
    d.window_plans(static_cast<std::uint32_t>(window_plans));
    d.solve_ms_p50(p50);
    d.solve_ms_p99(p99);
    d.solve_ms_max(max);
    d.last_status(client::to_wire(last_status));
    d.last_message(last_message);
    d.states_skipped(states_skipped);
    d.second_writer_samples(second_writer);
    d.sessions(counters.sessions);
    diagnostics_writer->write(d);

    const bool anything = window_plans > 0 || !(counters == reported) || skipped_now != reported_skipped ||
                          states_skipped != reported_states_skipped || second_writer != reported_second_writer;
    if (options.log && anything) {
      std::ostringstream line;
      line << std::fixed << std::setprecision(2) << "safewalk-server: stats at " << std::setprecision(1)
           << d.uptime() << " s: " << d.plans() << " plans (" << window_plans << " in " << window
           << " s), solve p50 " << std::setprecision(2) << p50 << " ms p99 " << p99 << " ms max " << max
           << " ms; refused " << counters.states_refused << " states, " << counters.goals_refused << " goals, "
           << counters.crowds_refused << " crowds";
      if (refusals_unprinted > 0) line << " (" << refusals_unprinted << " refusals not printed this period)";
      line << "; skipped " << skipped_now << " inputs, " << states_skipped << " states; second writer "
           << second_writer << " samples; sessions " << counters.sessions << "; solver failures "
           << counters.solver_failures
           << "; last " << planner::to_string(last_status);
      *options.log << line.str() << std::endl;
    }
    reported = counters;
    reported_skipped = skipped_now;
    reported_states_skipped = states_skipped;
    reported_second_writer = second_writer;
    window_solve_ms.clear();
    window_start = now;
    refusal_lines = 0;
    refusals_unprinted = 0;
  }
};

ServerApp::ServerApp(const ServerOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = options;
  // The pinned map is hashed once, by load_obstacles, on the bytes it parses.
  s.config = load_server_config(options, planner::MapPin::Defer);
  s.planner = std::make_unique<planner::Planner>(s.config, load_obstacles(s.config));

  s.node = std::make_unique<client::Node>(
      options.domain_id, client::NodeOptions{options.qos_file, options.security_dir, options.robot_id});
  s.plans = std::make_unique<client::Writer<safewalk::WalkPlan>>(*s.node);
  s.diagnostics_writer = std::make_unique<client::Writer<safewalk::ServerDiagnostics>>(*s.node);
  const std::string& id = s.options.robot_id;
  const auto writer_timeout = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(options.robot_timeout));
  s.state_gate = std::make_unique<WriterGate>(writer_timeout);
  s.crowd_gate = std::make_unique<WriterGate>(writer_timeout);
  s.goals = std::make_unique<client::Reader<safewalk::WalkGoal>>(*s.node, [this, &id](safewalk::WalkGoal&& g) {
    if (g.robot_id() == id) impl_->push(std::move(g));
  });
  s.crowds = std::make_unique<SourcedReader<safewalk::CrowdObservation>>(
      *s.node,
      [this, &id](safewalk::CrowdObservation&& c, const WriterId& w) {
        if (c.robot_id() == id) impl_->push(std::move(c), w, *impl_->crowd_gate, impl_->crowd_conflict, "crowds");
      },
      [this](const WriterId& w) { impl_->unmatched(w, *impl_->crowd_gate, false); });
  s.states = std::make_unique<SourcedReader<safewalk::RobotState>>(
      *s.node,
      [this, &id](safewalk::RobotState&& r, const WriterId& w) {
        if (r.robot_id() == id) impl_->push(std::move(r), w, *impl_->state_gate, impl_->state_conflict, "states");
      },
      [this](const WriterId& w) { impl_->unmatched(w, *impl_->state_gate, true); });

  std::ostringstream banner;
  banner << "safewalk-server " << kVersion << ": domain " << options.domain_id << ", robot '" << id
         << "', strategy " << planner::to_string(s.config.strategy) << ", map "
         << (s.config.map_file.empty() ? std::string("none") : "'" + s.config.map_file + "'") << ", config '"
         << (options.config_file.empty() ? default_config_file() : options.config_file) << "', qos '"
         << s.node->qos_file() << "', wire version " << safewalk::WIRE_VERSION
         << (options.security_dir.empty() ? std::string(", no DDS Security")
                                          : ", DDS Security '" + options.security_dir + "'");
  if (options.stats_period > 0) banner << ", statistics every " << options.stats_period << " s";
  if (options.robot_timeout > 0) banner << ", robot timeout " << options.robot_timeout << " s";
  s.banner = banner.str();
  if (options.log) *options.log << s.banner << std::endl;
}

ServerApp::~ServerApp() = default;

void ServerApp::run() {
  Impl& s = *impl_;
  const bool reporting = s.options.stats_period > 0;
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(reporting ? s.options.stats_period : 0.0));
  const bool timing_out = s.options.robot_timeout > 0;
  const auto robot_timeout = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(timing_out ? s.options.robot_timeout : 0.0));
  SteadyClock::time_point next_report = SteadyClock::now() + period;
  for (;;) {
    Inbox::Batch batch;
    std::optional<Impl::Conflict> state_conflict, crowd_conflict;
    bool unmatched = false;
    {
      std::unique_lock<std::mutex> lock(s.mutex);
      const auto ready = [&] {
        return s.stopping || !s.inbox.empty() || s.state_conflict || s.crowd_conflict || s.state_owner_unmatched;
      };
      const bool silence_watch = timing_out && s.in_session;
      if (reporting || silence_watch) {
        auto wake = reporting ? next_report : SteadyClock::time_point::max();
        if (silence_watch) wake = std::min(wake, s.last_state_time + robot_timeout);
        s.changed.wait_until(lock, wake, ready);
      } else {
        s.changed.wait(lock, ready);
      }
      if (s.stopping) break;
      batch = s.inbox.take();
      state_conflict = std::exchange(s.state_conflict, std::nullopt);
      crowd_conflict = std::exchange(s.crowd_conflict, std::nullopt);
      unmatched = std::exchange(s.state_owner_unmatched, false);
    }
    if (state_conflict) s.report_conflict(*state_conflict);
    if (crowd_conflict) s.report_conflict(*crowd_conflict);
    if (unmatched) s.end_session("state writer left (unmatched)");
    if (batch.state) s.begin_session_for(*batch.state);  // before its goal and crowd: they are of its session
    if (batch.goal) s.handle(*batch.goal);
    if (batch.crowd) s.handle(*batch.crowd);
    if (batch.state) s.handle(*batch.state);
    const auto now = SteadyClock::now();
    if (timing_out && s.in_session && now - s.last_state_time >= robot_timeout) {
      std::ostringstream why;
      why << std::setprecision(2) << "silent for " << std::chrono::duration<double>(now - s.last_state_time).count() << " s (--robot-timeout "
          << s.options.robot_timeout << " s)";
      s.end_session(why.str());
    }
    if (reporting && now >= next_report) {
      s.report(now);
      while (next_report <= now) next_report += period;
    }
  }
  if (reporting) s.report(SteadyClock::now());  // the last period's statistics
}

void ServerApp::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->changed.notify_all();
}

std::uint64_t ServerApp::plans_published() const { return impl_->published.load(); }
const std::string& ServerApp::banner() const { return impl_->banner; }
const planner::PlannerConfig& ServerApp::config() const { return impl_->config; }

}  // namespace safewalk::service
