// A minimal robot driving safewalk-server in lockstep: what a robot program
// does, with the client library only.
//
//   minimal_robot [--domain N] [--walk SEC] [--speed V]
//
// It walks forward at V m/s (velocity goal) for SEC seconds of robot time,
// then asks to stop and settles on one foot. The "robot" is a point-mass
// CoM: it applies the first jerk of every plan for tau (a triple
// integrator), as a real robot's controller would track the plan. One line
// per plan; a summary line at the end; exit 0 when it walked, 1 on errors.
#include "safewalk/client/convert.hpp"  // to_string(PlanStatus)
#include "safewalk/client/node.hpp"     // Node, Writer, Reader
#include "safewalk/client/robot.hpp"    // first_sample, next_state

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>

using namespace std::chrono_literals;
namespace client = safewalk::client;

namespace {

constexpr double kTau = 0.1;       // s: the server's control period (plan.tau)
constexpr double kSettle = 3.0;    // s: robot time given to the stop
constexpr auto kMatch = 10s;       // wait this long for the server
constexpr auto kPlanTimeout = 5s;  // a plan takes milliseconds; this long means the server is gone

// The CoM as a triple integrator: constant jerk j for dt.
struct Com {
  double p[2] = {0.0, 0.0}, v[2] = {0.0, 0.0}, a[2] = {0.0, 0.0};
  void apply(const safewalk::Vec2& jerk, double dt) {
    const double j[2] = {jerk.x(), jerk.y()};
    for (int i = 0; i < 2; ++i) {
      p[i] += v[i] * dt + a[i] * dt * dt / 2 + j[i] * dt * dt * dt / 6;
      v[i] += a[i] * dt + j[i] * dt * dt / 2;
      a[i] += j[i] * dt;
    }
  }
};

safewalk::Vec2 vec(double x, double y) {
  safewalk::Vec2 v;
  v.x(x);
  v.y(y);
  return v;
}

safewalk::WalkGoal goal(std::uint64_t seq, safewalk::GoalMode mode, double vx) {
  safewalk::WalkGoal g;
  g.robot_id("robot");
  g.seq(seq);
  g.mode(mode);
  g.velocity(vec(vx, 0.0));
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  int domain = 0;
  double walk = 5.0, speed = 0.3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--domain")) domain = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--walk")) walk = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--speed")) speed = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: minimal_robot [--domain N] [--walk SEC] [--speed V]\n");
      return 2;
    }
  }
  try {
    // The default QoS is the installed package's qos.xml ($SAFEWALK_QOS_FILE overrides).
    client::Node node(domain);
    client::Writer<safewalk::WalkGoal> goals(node);
    client::Writer<safewalk::RobotState> states(node);
    client::Reader<safewalk::WalkPlan> plans(node);

    // Pitfall 1: a goal written before the server's reader matched is not
    // applied before our first states. write_when_matched waits for the
    // match and for the server's acknowledgment, and throws if nobody is there.
    goals.write_when_matched(goal(1, safewalk::GOAL_VELOCITY, speed), kMatch);
    if (!states.wait_for_match(kMatch) || !plans.wait_for_match(kMatch)) {
      std::fprintf(stderr, "minimal_robot: the server's state reader or plan writer did not match\n");
      return 1;
    }

    // Standing on the left foot, CoM above it, the step just begun.
    Com com;
    safewalk::RobotState state;
    state.robot_id("robot");
    state.seq(1);
    state.support().side(safewalk::SIDE_LEFT);
    state.support().duration(0.8);

    int received = 0, steps = 0;
    bool stopping = false;
    const double end = walk + kSettle;
    while (state.stamp() < end) {
      if (!stopping && state.stamp() >= walk) {
        goals.write_when_matched(goal(2, safewalk::GOAL_STOP, 0.0), kMatch);
        stopping = true;
      }
      states.write(state);
      // Lockstep: the plan answering this state (plans of an earlier run,
      // kept by the transient local topic, answer other states: skipped).
      std::optional<safewalk::WalkPlan> plan;
      const auto deadline = std::chrono::steady_clock::now() + kPlanTimeout;
      while (!plan || plan->state_seq() != state.seq() || plan->stamp() != state.stamp()) {
        const auto left = deadline - std::chrono::steady_clock::now();
        if (left <= 0s || !(plan = plans.wait_for_sample(left))) {
          std::fprintf(stderr, "minimal_robot: no plan for state %llu\n", static_cast<unsigned long long>(state.seq()));
          return 1;
        }
      }
      ++received;
      // The server says what it made of our latest goal in every plan.
      if (plan->goal_fate() == safewalk::GOAL_REFUSED) {
        std::fprintf(stderr, "minimal_robot: goal %llu refused: %s\n",
                     static_cast<unsigned long long>(plan->goal_seq()), plan->goal_message().c_str());
        return 1;
      }

      // Pitfall 2: a refused state's plan has no samples. Hold still then.
      const safewalk::PlanSample* first = client::first_sample(*plan);
      com.apply(first ? first->jerk() : vec(0.0, 0.0), kTau);

      // Pitfall 3: the next state's support foot, step_elapsed and the
      // duration the plan gave the foot (extended while settling) come from
      // the plan: next_state switches feet when the step ends.
      const safewalk::RobotState next = client::next_state(
          state, *plan, kTau, vec(com.p[0], com.p[1]), vec(com.v[0], com.v[1]), vec(com.a[0], com.a[1]));
      if (next.support().side() != state.support().side()) ++steps;
      std::printf("plan %3llu  %-26s com %6.3f %6.3f  %s foot  %.1f/%.1f s%s%s\n",
                  static_cast<unsigned long long>(plan->state_seq()), client::to_string(plan->status()).c_str(),
                  com.p[0], com.p[1], client::to_string(next.support().side()).c_str(), next.step_elapsed(),
                  next.support().duration(), first ? "" : "  (no samples: ", first ? "" : (plan->message() + ")").c_str());
      state = next;
    }
    std::printf("minimal_robot: %d plans, walked %.3f m forward, %d steps, speed %.3f m/s at the end\n", received,
                com.p[0], steps, com.v[0]);
    return received > 0 && com.p[0] > 0.0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "minimal_robot: %s\n", e.what());
    return 1;
  }
}
