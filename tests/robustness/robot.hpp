// Helpers of the robustness tests: safewalk-server as a child process, a
// robot in lockstep with it (its own participant), and the server's VmRSS.
#pragma once

#include "dds_test_support.hpp"

#include "safewalk/client/node.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace safewalk::test {

namespace client = safewalk::client;

using namespace std::chrono_literals;

inline std::unique_ptr<ChildProcess> start_server(int domain, const std::string& robot,
                                                  std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--domain", std::to_string(domain), "--robot-id", robot};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<ChildProcess>(SAFEWALK_SERVER_BIN, args);
}

/// A robot (or any writer of the robot's inputs) on its own participant.
struct Robot {
  Robot(int domain, std::string id)
      : robot_id(std::move(id)), node(domain), states(node), goals(node), crowds(node), plans(node) {}

  /// Every writer and the plan reader are matched with the server.
  bool matched() {
    return states.wait_for_match(10s) && goals.wait_for_match(10s) && crowds.wait_for_match(10s) &&
           plans.wait_for_match(10s);
  }
  void goal(const safewalk::WalkGoal& g) {
    goals.write(g);
    EXPECT_TRUE(goals.wait_for_acknowledgments(5s));
  }
  /// Lockstep: the crowd, acknowledged, before the state.
  void crowd(const safewalk::CrowdObservation& c) {
    crowds.write(c);
    EXPECT_TRUE(crowds.wait_for_acknowledgments(5s));
  }
  /// Writes the state; the plan answering it (state_seq and stamp), others skipped.
  std::optional<safewalk::WalkPlan> plan_for(const safewalk::RobotState& s, client::Duration timeout = 10s) {
    states.write(s);
    return plan_answering(s, timeout);
  }
  std::optional<safewalk::WalkPlan> plan_answering(const safewalk::RobotState& s, client::Duration timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= client::Duration::zero()) return std::nullopt;
      auto p = plans.wait_for_sample(left);
      if (!p) return std::nullopt;
      if (p->state_seq() == s.seq() && p->stamp() == s.stamp()) return p;
      others.push_back(*p);
    }
  }

  std::string robot_id;
  client::Node node;
  client::Writer<safewalk::RobotState> states;
  client::Writer<safewalk::WalkGoal> goals;
  client::Writer<safewalk::CrowdObservation> crowds;
  client::Reader<safewalk::WalkPlan> plans;
  std::vector<safewalk::WalkPlan> others;  // plans that answered no state of plan_for
};

/// A state at `seq` with stamp 0.1 seq (standing_state) of `robot`.
inline safewalk::RobotState state_at(const std::string& robot, std::uint64_t seq) { return standing_state(robot, seq); }

/// Two people ahead, walking towards the robot, observed at `stamp`.
inline safewalk::CrowdObservation two_people(const std::string& robot, std::uint64_t seq, double stamp) {
  safewalk::CrowdObservation c;
  c.robot_id(robot);
  c.seq(seq);
  c.stamp(stamp);
  c.position_uncertainty(-1.0);
  c.velocity_uncertainty(-1.0);
  c.people().resize(2);
  for (int i = 0; i < 2; ++i) {
    safewalk::Person& p = c.people()[i];
    p.id(static_cast<std::uint32_t>(i + 1));
    p.position().x(3.0 + i);
    p.position().y(i == 0 ? 0.6 : -0.8);
    p.velocity().x(-0.4);
    p.radius(0.3);
  }
  return c;
}

/// VmRSS of process `pid`, kB (-1 when unreadable).
inline long vm_rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      long kb = -1;
      in >> kb;
      return kb;
    }
    std::getline(in, key);
  }
  return -1;
}

/// The lines of `text` that start with `prefix`.
inline int count_lines_starting(const std::string& text, const std::string& prefix) {
  int n = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (text.compare(pos, prefix.size(), prefix) == 0) ++n;
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  return n;
}

}  // namespace safewalk::test
