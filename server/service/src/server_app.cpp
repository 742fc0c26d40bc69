// safewalk::service — ServerApp: DDS listeners queue, run() plans.
#include "safewalk/service/server_app.hpp"

#include "safewalk/client/convert.hpp"
#include "safewalk/client/node.hpp"
#include "safewalk/planner/planner.hpp"

#include "safewalk/obstacles/obstacle_map.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <variant>

namespace safewalk::service {

const char* default_config_file() { return SAFEWALK_DEFAULT_SERVER_CONFIG; }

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

  // Worker-thread state (run() only).
  std::uint64_t plan_seq = 0;
  std::atomic<std::uint64_t> published{0};
  planner::CrowdObservation crowd;
  planner::Plan invalid;
  safewalk::WalkPlan wire_plan;

  // DDS last: destroyed first, so no listener runs into a dead queue.
  std::unique_ptr<client::Node> node;
  std::unique_ptr<client::Writer<safewalk::WalkPlan>> plans;
  std::unique_ptr<client::Reader<safewalk::WalkGoal>> goals;
  std::unique_ptr<client::Reader<safewalk::CrowdObservation>> crowds;
  std::unique_ptr<client::Reader<safewalk::RobotState>> states;

  void push(Event&& event) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      const bool latest_wins = !std::holds_alternative<safewalk::RobotState>(event);
      if (latest_wins && !queue.empty() && queue.back().index() == event.index()) {
        queue.back() = std::move(event);
      } else {
        queue.push_back(std::move(event));
      }
    }
    changed.notify_one();
  }

  void handle(const safewalk::WalkGoal& goal) {
    try {
      planner->set_goal(client::from_wire(goal));  // a refusal is reported by the next plan
    } catch (const client::InvalidMessage& e) {
      planner->refuse_goal(goal.seq(), e.what());
    }
  }

  void handle(const safewalk::CrowdObservation& observation) {
    client::from_wire(observation, crowd);
    planner->set_crowd(crowd);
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
    client::to_wire(*plan, options.robot_id, ++plan_seq, wire_plan);
    plans->write(wire_plan);
    ++published;
  }
};

ServerApp::ServerApp(const ServerOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = options;
  s.config = load_server_config(options);
  s.planner = std::make_unique<planner::Planner>(s.config, load_obstacles(s.config));

  s.node = std::make_unique<client::Node>(options.domain_id, options.qos_file);
  s.plans = std::make_unique<client::Writer<safewalk::WalkPlan>>(*s.node);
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
}

ServerApp::~ServerApp() = default;

void ServerApp::run() {
  Impl& s = *impl_;
  for (;;) {
    Event event;
    {
      std::unique_lock<std::mutex> lock(s.mutex);
      s.changed.wait(lock, [&] { return s.stopping || !s.queue.empty(); });
      if (s.stopping) return;
      event = std::move(s.queue.front());
      s.queue.pop_front();
    }
    std::visit([&](const auto& sample) { s.handle(sample); }, event);
  }
}

void ServerApp::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->changed.notify_all();
}

std::uint64_t ServerApp::plans_published() const { return impl_->published.load(); }
const planner::PlannerConfig& ServerApp::config() const { return impl_->config; }

}  // namespace safewalk::service
