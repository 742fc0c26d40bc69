// Helpers of the DDS loopback tests: a private domain id (private_domain.hpp), the
// real safewalk-server as a child process, and well-formed inputs.
#pragma once

#include "private_domain.hpp"
#include "safewalk.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <optional>
#include <spawn.h>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <fcntl.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace safewalk::test {

/// A child process started with posix_spawn; stdout and stderr go to files.
/// The destructor kills it (SIGKILL) if it still runs.
class ChildProcess {
 public:
  ChildProcess(const std::string& program, const std::vector<std::string>& args) {
    const std::string base = "/tmp/safewalk-test-" + std::to_string(getpid()) + "-" + std::to_string(++counter());
    stdout_file_ = base + ".out";
    stderr_file_ = base + ".err";
    std::vector<std::string> argv_strings{program};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_strings) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, stdout_file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, stderr_file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid_, program.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw std::runtime_error("cannot start " + program + ": " + std::to_string(rc));
  }
  ~ChildProcess() {
    if (running()) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    std::remove(stdout_file_.c_str());
    std::remove(stderr_file_.c_str());
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int sig) const { kill(pid_, sig); }

  /// True while the process has not exited (reaps it when it has).
  bool running() {
    if (status_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      status_ = status;
      return false;
    }
    return true;
  }

  /// waitpid() status once exited within `timeout`, else nullopt.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return status_;
  }

  /// What the process wrote on stdout / stderr so far.
  std::string stdout_text() const { return read(stdout_file_); }
  std::string stderr_text() const { return read(stderr_file_); }

 private:
  static std::string read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  static int& counter() {
    static int n = 0;
    return n;
  }
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::string stdout_file_;
  std::string stderr_file_;
};

/// A robot standing on its left foot at the origin, CoM above the foot
/// (at rest CoP = CoM, so the CoM must lie in the support foot), inward.
inline safewalk::RobotState standing_state(const std::string& robot_id, std::uint64_t seq) {
  safewalk::RobotState s;
  s.robot_id(robot_id);
  s.seq(seq);
  s.stamp(0.1 * static_cast<double>(seq));
  s.com().x(0.0);
  s.com().y(0.0);
  s.support().position().x(0.0);
  s.support().position().y(0.0);
  s.support().theta(0.0);
  s.support().side(safewalk::SIDE_LEFT);
  s.support().start_time(s.stamp());
  s.support().duration(0.8);
  s.step_elapsed(0.0);
  return s;
}

inline safewalk::WalkGoal velocity_goal(const std::string& robot_id, std::uint64_t seq, double vx) {
  safewalk::WalkGoal g;
  g.robot_id(robot_id);
  g.seq(seq);
  g.mode(safewalk::GOAL_VELOCITY);
  g.velocity().x(vx);
  g.velocity().y(0.0);
  return g;
}

inline safewalk::CrowdObservation crowd_of(const std::string& robot_id, std::uint64_t seq, std::size_t people,
                                           double radius = 0.5) {
  safewalk::CrowdObservation c;
  c.robot_id(robot_id);
  c.seq(seq);
  c.stamp(0.0);
  c.position_uncertainty(-1.0);
  c.velocity_uncertainty(-1.0);
  c.people().resize(people);
  for (std::size_t i = 0; i < people; ++i) {
    safewalk::Person& p = c.people()[i];
    p.id(static_cast<std::uint32_t>(i));
    // A line of people far ahead (20 m + 1.5 m apart), walking away.
    p.position().x(20.0 + 1.5 * static_cast<double>(i % 1000));
    p.position().y(1.5 * static_cast<double>(i / 1000));
    p.velocity().x(0.5);
    p.radius(radius);
  }
  return c;
}

/// A plan with every field set to a distinct value (19 samples, 3 steps).
inline safewalk::WalkPlan sample_plan(std::uint64_t seq) {
  safewalk::WalkPlan p;
  p.robot_id("robot");
  p.seq(seq);
  p.state_seq(seq + 100);
  p.stamp(1.25);
  p.status(safewalk::PLAN_COLLISION_MITIGATION);
  p.message("a person approaches from the left");
  p.collision_delay(7);
  p.collision_velocity_robot(-0.125);
  p.collision_velocity_person(0.75);
  p.wire_version(safewalk::WIRE_VERSION);
  p.strategy("mitigation");
  p.tau(0.1);
  p.obstacle_clearance(2.5);
  for (int i = 0; i < 19; ++i) {
    safewalk::PlanSample s;
    s.time(1.25 + 0.1 * i);
    s.com().x(0.01 * i);
    s.com().y(-0.02 * i);
    s.com_velocity().x(0.3);
    s.com_velocity().y(0.001 * i);
    s.com_acceleration().x(-0.5);
    s.com_acceleration().y(0.25);
    s.cop().x(0.011 * i);
    s.cop().y(0.05);
    s.jerk().x(1.5 - i);
    s.jerk().y(-2.0 + i);
    p.samples().push_back(s);
  }
  for (int i = 0; i < 3; ++i) {
    safewalk::Footstep f;
    f.position().x(0.2 * i);
    f.position().y(i % 2 == 0 ? 0.1 : -0.1);
    f.theta(0.05 * i);
    f.side(i % 2 == 0 ? safewalk::SIDE_LEFT : safewalk::SIDE_RIGHT);
    f.start_time(1.25 + 0.8 * i);
    f.duration(0.8);
    p.footsteps().push_back(f);
  }
  p.stats().solve_ms(0.42);
  p.stats().iterations_max(31);
  p.goal_seq(5);
  p.goal_fate(safewalk::GOAL_REFUSED);
  p.goal_message("goal.max_speed: 9 m/s is above goal.max_speed_limit");
  p.stats().iterations(12);
  p.stats().active_set_changes(5);
  p.stats().levels(21);
  p.sqp().method("safe");
  p.sqp().newton_iterations(4);
  p.sqp().first_feasible_iteration(2);
  p.sqp().relaxed(true);
  p.sqp().factorizations(17);
  p.sqp().factorization_lower_bound(6);
  p.sqp().termination("feasible");
  p.sqp().qp_ms(0.125);
  p.sqp().total_ms(0.375);
  return p;
}

}  // namespace safewalk::test
