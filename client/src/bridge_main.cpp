// safewalk-bridge — the safewalk topics for programs that speak JSON lines
// (any language, through a pipe): reads one JSON object a line on stdin,
// writes it on DDS, and prints on stdout, one JSON line each, the plans
// answering its states (exactly safewalk-listen's format) and an error line
// for every input line it refuses.
//
//   safewalk-bridge [--domain N] [--robot-id ID] [--qos FILE] [--security DIR/sim]
//                   [--timeout SEC] [--discovery-timeout SEC]
//
// Input lines (the envelope: one object with exactly one of these keys; the
// inner objects are safewalk-listen's, see safewalk/client/json.hpp; their
// robot_id may be left out: --robot-id's is used):
//   {"goal": {WalkGoal}}           waits for the server's goal reader, writes, waits for its acknowledgment
//   {"crowd": {CrowdObservation}}  waits for the server's crowd reader, writes, waits for its acknowledgment
//   {"state": {RobotState}}        writes, then waits for the plan answering it (lockstep)
// Empty lines are skipped.
//
// Output lines:
//   {WalkPlan}                     every plan of a state this bridge wrote, as it arrives; a state's
//                                  answer comes before the next input line is read
//   {"error": "...", "line": N}    input line N (from 1) was refused or not answered; the bridge goes on
//
// Exit status: 0 at the end of stdin; 1 when the DDS entities cannot be
// created; 2 for a bad command line.
#include "safewalk/client/json.hpp"
#include "safewalk/client/node.hpp"

#include "safewalk/cli.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <deque>
#include <iostream>
#include <string>
#include <thread>
#include <utility>

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr int kMaxDomain = 232;                        // Fast DDS's largest domain id
constexpr std::size_t kRememberedStates = 64;          // states whose late plans are still printed
constexpr auto kStalePlanSettle = std::chrono::milliseconds(300);  // for the plan left on the topic to arrive
constexpr auto kPoll = std::chrono::milliseconds(20);  // sample waits

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

struct Options {
  int domain = 0;
  std::string robot_id = "robot";
  std::string qos;
  std::string security;  // DDS Security role folder (a sim role: goals, crowds, states, plans); "" = none
  double timeout = 5.0;            // s for a plan or an acknowledgment
  double discovery_timeout = 10.0; // s for the server's readers
};

/// An input line refused or not answered: becomes an error line.
class LineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string line_of(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

class Bridge {
 public:
  explicit Bridge(const Options& o)
      : options_(o), node_(o.domain, safewalk::client::NodeOptions{o.qos, o.security, o.robot_id}), goals_(node_), crowds_(node_), states_(node_), plans_(node_) {}

  /// Handles input line number `n`; prints its plan or error line.
  void handle(const std::string& text, long n) {
    print_arrived_plans();
    try {
      dispatch(parse(text));
    } catch (const LineError& e) {
      print(json{{"error", e.what()}, {"line", n}});
    } catch (const safewalk::client::JsonError& e) {
      print(json{{"error", e.what()}, {"line", n}});
    } catch (const safewalk::client::DdsError& e) {
      print(json{{"error", e.what()}, {"line", n}});
    }
  }

 private:
  static json parse(const std::string& text) {
    try {
      return json::parse(text);
    } catch (const json::parse_error& e) {
      std::string what = e.what();  // "[json.exception.parse_error.101] parse error at ..."
      if (const auto end = what.find("] "); what.rfind("[json.exception", 0) == 0 && end != std::string::npos)
        what = what.substr(end + 2);
      throw LineError("not JSON: " + what);
    }
  }

  void dispatch(json envelope) {
    if (!envelope.is_object() || envelope.size() != 1)
      throw LineError(R"(expected one object with one key: {"goal": {...}}, {"crowd": {...}} or {"state": {...}})");
    const std::string kind = envelope.begin().key();
    json& body = envelope.begin().value();
    if (body.is_object() && !body.contains("robot_id")) body["robot_id"] = options_.robot_id;
    if (kind == "goal") {
      send(goals_, safewalk::client::from_json<safewalk::WalkGoal>(body, kind), "safewalk/goal");
    } else if (kind == "crowd") {
      send(crowds_, safewalk::client::from_json<safewalk::CrowdObservation>(body, kind), "safewalk/crowd");
    } else if (kind == "state") {
      request_plan(safewalk::client::from_json<safewalk::RobotState>(body, kind));
    } else {
      throw LineError("unknown key '" + kind + R"(': expected "goal", "crowd" or "state")");
    }
  }

  template <class W>
  void wait_for_reader(const W& writer, const char* topic) const {
    if (!writer.wait_for_match(seconds(options_.discovery_timeout)))
      throw LineError(std::string("no safewalk-server reads ") + topic + " on domain " +
                      std::to_string(options_.domain) + " (waited " + std::to_string(options_.discovery_timeout) +
                      " s; is safewalk-server running with the same --domain?)");
  }

  // A goal or crowd: in the server's queue before the next line is read (a
  // goal before the first state, the crowd of period k before state k).
  template <class W, class T>
  void send(W& writer, const T& sample, const char* topic) {
    wait_for_reader(writer, topic);
    writer.write(sample);
    if (!writer.wait_for_acknowledgments(seconds(options_.timeout)))
      throw LineError(std::string("written on ") + topic + " but not acknowledged within " +
                      std::to_string(options_.timeout) + " s");
  }

  void request_plan(const safewalk::RobotState& state) {
    wait_for_reader(states_, "safewalk/robot_state");
    if (!plans_.wait_for_match(seconds(options_.discovery_timeout)))
      throw LineError("no safewalk-server writes safewalk/plan on domain " + std::to_string(options_.domain));
    if (first_state_) drop_stale_plans();
    first_state_ = false;
    states_.write(state);
    written_.emplace_back(state.robot_id(), std::make_pair(state.seq(), state.stamp()));
    if (written_.size() > kRememberedStates) written_.pop_front();
    const auto deadline = Clock::now() + seconds(options_.timeout);
    for (;;) {
      const auto now = Clock::now();
      if (now >= deadline) break;
      auto plan = plans_.wait_for_sample(std::min<Clock::duration>(deadline - now, kPoll));
      if (!plan || !answers_written_state(*plan)) continue;
      print(safewalk::client::to_json(*plan));
      if (plan->robot_id() == state.robot_id() && plan->state_seq() == state.seq() && plan->stamp() == state.stamp())
        return;
    }
    throw LineError("no plan for state " + std::to_string(state.seq()) + " within " +
                    std::to_string(options_.timeout) + " s");
  }

  // Plans are TRANSIENT_LOCAL: the last plan of an earlier run arrives on
  // matching. Give it a moment, then drop whatever came before the first state.
  void drop_stale_plans() {
    const auto settle = Clock::now() + kStalePlanSettle;
    while (plans_.queued() == 0 && Clock::now() < settle) std::this_thread::sleep_for(kPoll);
    while (plans_.take()) {
    }
  }

  bool answers_written_state(const safewalk::WalkPlan& plan) const {
    for (const auto& [robot_id, seq_stamp] : written_)
      if (robot_id == plan.robot_id() && seq_stamp.first == plan.state_seq() && seq_stamp.second == plan.stamp())
        return true;
    return false;
  }

  // Late answers (after their state's timeout) that came while idle.
  void print_arrived_plans() {
    while (auto plan = plans_.take())
      if (answers_written_state(*plan)) print(safewalk::client::to_json(*plan));
  }

  static void print(const json& j) { std::cout << line_of(j) << '\n' << std::flush; }

  Options options_;
  safewalk::client::Node node_;
  safewalk::client::Writer<safewalk::WalkGoal> goals_;
  safewalk::client::Writer<safewalk::CrowdObservation> crowds_;
  safewalk::client::Writer<safewalk::RobotState> states_;
  safewalk::client::Reader<safewalk::WalkPlan> plans_;
  bool first_state_ = true;
  std::deque<std::pair<std::string, std::pair<std::uint64_t, double>>> written_;  // robot_id, (seq, stamp)
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"safewalk-bridge: JSON lines on stdin to the safewalk topics, plans back as JSON lines on stdout"};
  Options o;
  app.add_option("--domain", o.domain, "DDS domain id (0..232)")->capture_default_str()->check(CLI::Range(0, kMaxDomain));
  app.add_option("--robot-id", o.robot_id, "robot id of the input objects that give none")->capture_default_str();
  app.add_option("--qos", o.qos, "QoS profile XML (default: $SAFEWALK_QOS_FILE, else the data directory's qos.xml)");
  app.add_option("--security", o.security,
                 "DDS Security role folder of scripts/security-setup (DIR/sim or DIR/sim-ID; docs/security.md)");
  app.add_option("--timeout", o.timeout, "s to wait for a state's plan or a goal's / crowd's acknowledgment")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--discovery-timeout", o.discovery_timeout, "s to wait for the server's readers")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  safewalk::cli::add_version_flag(app, "safewalk-bridge");
  if (const auto done = safewalk::cli::parse(app, argc, argv)) return *done;
  try {
    Bridge bridge(o);
    std::string text;
    for (long n = 1; std::getline(std::cin, text); ++n)
      if (text.find_first_not_of(" \t\r") != std::string::npos) bridge.handle(text, n);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "safewalk-bridge: " << e.what() << '\n';
    return 1;
  }
}
