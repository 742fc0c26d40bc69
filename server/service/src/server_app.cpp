// safewalk::service — ServerApp: DDS listeners queue, run() plans.
#include "safewalk/service/server_app.hpp"

#include "safewalk/client/convert.hpp"
#include "safewalk/client/node.hpp"
#include "safewalk/planner/planner.hpp"

#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/paths/data_dir.hpp"
#include "safewalk/version.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <optional>
#include <ostream>
#include <sstream>
#include <variant>
#include <vector>

namespace safewalk::service {

const char* default_config_file() { return paths::server_config_file(); }

planner::PlannerConfig load_server_config(const ServerOptions& options) {
  const std::string file = options.config_file.empty() ? default_config_file() : options.config_file;
  planner::PlannerConfig config = planner::load_config(file);
  if (!options.strategy.empty()) config.strategy = planner::parse_strategy(options.strategy);
  try {
    // --map is looked up from the current directory, the config's map from
    // the config file's folder (then the map search path of resolve_map_path).
    if (!options.map_file.empty()) {
      config.map_file = obstacles::resolve_map_path(options.map_file);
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
  try {
    return obstacles::load_map(config.map_file, options);
  } catch (const obstacles::MapError& e) {
    throw planner::ConfigError(e.what());
  } catch (const std::invalid_argument& e) {
    throw planner::ConfigError("map '" + config.map_file + "': " + e.what());
  }
}

using Event = std::variant<safewalk::RobotState, safewalk::WalkGoal, safewalk::CrowdObservation>;
using SteadyClock = std::chrono::steady_clock;

// The q-quantile (0..1) of `v` by the nearest-rank rule; reorders v. 0 when empty.
double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  const std::size_t k = std::min(v.size() - 1, rank == 0 ? 0 : rank - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// What the server has done since it started (ServerDiagnostics' counters).
struct Counters {
  std::uint64_t states = 0, states_refused = 0;
  std::uint64_t goals = 0, goals_refused = 0;
  std::uint64_t crowds = 0, crowds_refused = 0;
  std::uint64_t solver_failures = 0;
  bool operator==(const Counters& o) const {
    return states == o.states && states_refused == o.states_refused && goals == o.goals &&
           goals_refused == o.goals_refused && crowds == o.crowds && crowds_refused == o.crowds_refused &&
           solver_failures == o.solver_failures;
  }
};

}  // namespace

struct ServerApp::Impl {
  ServerOptions options;
  planner::PlannerConfig config;
  std::unique_ptr<planner::Planner> planner;

  // Arrival-ordered input queue (filled by the DDS listener threads).
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Event> queue;
  bool stopping = false;

  std::uint64_t skipped = 0;  // goals and crowds replaced in the queue (under `mutex`)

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
  std::uint64_t reported_skipped = 0;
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
  std::unique_ptr<client::Reader<safewalk::CrowdObservation>> crowds;
  std::unique_ptr<client::Reader<safewalk::RobotState>> states;

  void push(Event&& event) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      const bool latest_wins = !std::holds_alternative<safewalk::RobotState>(event);
      if (latest_wins && !queue.empty() && queue.back().index() == event.index()) {
        queue.back() = std::move(event);
        ++skipped;
      } else {
        queue.push_back(std::move(event));
      }
    }
    changed.notify_one();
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
    std::string why;
    try {
      why = planner->set_goal(client::from_wire(goal));  // a refusal is reported by the plans
    } catch (const client::InvalidMessage& e) {
      why = e.what();
      planner->refuse_goal(goal.seq(), why);
    }
    if (why.empty()) return;
    ++counters.goals_refused;
    refused("goal", goal.seq(), why + " (previous goal kept)");
  }

  void handle(const safewalk::CrowdObservation& observation) {
    ++counters.crowds;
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
    plans->write(wire_plan);
    ++published;
  }

  // The statistics of the period that ends now: a ServerDiagnostics sample,
  // and a line on the log when anything happened since the last line.
  void report(SteadyClock::time_point now) {
    std::uint64_t skipped_now;
    {
      std::lock_guard<std::mutex> lock(mutex);
      skipped_now = skipped;
    }
    const double window = std::chrono::duration<double>(now - window_start).count();
    const std::size_t window_plans = window_solve_ms.size();
    const double p50 = quantile(window_solve_ms, 0.50), p99 = quantile(window_solve_ms, 0.99);
    const double max = window_solve_ms.empty() ? 0.0 : *std::max_element(window_solve_ms.begin(), window_solve_ms.end());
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
    diagnostics_writer->write(d);

    const bool anything = window_plans > 0 || !(counters == reported) || skipped_now != reported_skipped;
    if (options.log && anything) {
      std::ostringstream line;
      line << std::fixed << std::setprecision(2) << "safewalk-server: stats at " << std::setprecision(1)
           << d.uptime() << " s: " << d.plans() << " plans (" << window_plans << " in " << window
           << " s), solve p50 " << std::setprecision(2) << p50 << " ms p99 " << p99 << " ms max " << max
           << " ms; refused " << counters.states_refused << " states, " << counters.goals_refused << " goals, "
           << counters.crowds_refused << " crowds";
      if (refusals_unprinted > 0) line << " (" << refusals_unprinted << " refusals not printed this period)";
      line << "; skipped " << skipped_now << " inputs; solver failures " << counters.solver_failures
           << "; last " << planner::to_string(last_status);
      *options.log << line.str() << std::endl;
    }
    reported = counters;
    reported_skipped = skipped_now;
    window_solve_ms.clear();
    window_start = now;
    refusal_lines = 0;
    refusals_unprinted = 0;
  }
};

ServerApp::ServerApp(const ServerOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = options;
  s.config = load_server_config(options);
  s.planner = std::make_unique<planner::Planner>(s.config, load_obstacles(s.config));

  s.node = std::make_unique<client::Node>(
      options.domain_id, client::NodeOptions{options.qos_file, options.security_dir, options.robot_id});
  s.plans = std::make_unique<client::Writer<safewalk::WalkPlan>>(*s.node);
  s.diagnostics_writer = std::make_unique<client::Writer<safewalk::ServerDiagnostics>>(*s.node);
  const std::string& id = s.options.robot_id;
  s.goals = std::make_unique<client::Reader<safewalk::WalkGoal>>(*s.node, [this, &id](safewalk::WalkGoal&& g) {
    if (g.robot_id() == id) impl_->push(std::move(g));
  });
  s.crowds = std::make_unique<client::Reader<safewalk::CrowdObservation>>(
      *s.node, [this, &id](safewalk::CrowdObservation&& c) {
        if (c.robot_id() == id) impl_->push(std::move(c));
      });
  s.states = std::make_unique<client::Reader<safewalk::RobotState>>(*s.node, [this, &id](safewalk::RobotState&& r) {
    if (r.robot_id() == id) impl_->push(std::move(r));
  });

  std::ostringstream banner;
  banner << "safewalk-server " << kVersion << ": domain " << options.domain_id << ", robot '" << id
         << "', strategy " << planner::to_string(s.config.strategy) << ", map "
         << (s.config.map_file.empty() ? std::string("none") : "'" + s.config.map_file + "'") << ", config '"
         << (options.config_file.empty() ? default_config_file() : options.config_file) << "', qos '"
         << s.node->qos_file() << "', wire version " << safewalk::WIRE_VERSION;
  if (options.stats_period > 0) banner << ", statistics every " << options.stats_period << " s";
  s.banner = banner.str();
  if (options.log) *options.log << s.banner << std::endl;
}

ServerApp::~ServerApp() = default;

void ServerApp::run() {
  Impl& s = *impl_;
  const bool reporting = s.options.stats_period > 0;
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(reporting ? s.options.stats_period : 0.0));
  SteadyClock::time_point next_report = SteadyClock::now() + period;
  for (;;) {
    std::optional<Event> event;
    {
      std::unique_lock<std::mutex> lock(s.mutex);
      const auto ready = [&] { return s.stopping || !s.queue.empty(); };
      if (reporting)
        s.changed.wait_until(lock, next_report, ready);
      else
        s.changed.wait(lock, ready);
      if (s.stopping) break;
      if (!s.queue.empty()) {
        event = std::move(s.queue.front());
        s.queue.pop_front();
      }
    }
    if (event) std::visit([&](const auto& sample) { s.handle(sample); }, *event);
    if (reporting) {
      const auto now = SteadyClock::now();
      if (now >= next_report) {
        s.report(now);
        while (next_report <= now) next_report += period;
      }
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
