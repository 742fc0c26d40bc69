// Prints every plan of a domain, one line each: what a monitor or logger
// subscribes to.
//
//   plan_listener [--domain N] [--count K]
//
// Exits after K plans (default: runs until killed).
#include "safewalk/client/convert.hpp"  // to_string(PlanStatus)
#include "safewalk/client/node.hpp"
#include "safewalk/client/robot.hpp"    // first_sample

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>

using namespace std::chrono_literals;
namespace client = safewalk::client;

int main(int argc, char** argv) {
  int domain = 0;
  long count = -1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--domain")) domain = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--count")) count = std::atol(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: plan_listener [--domain N] [--count K]\n");
      return 2;
    }
  }
  try {
    client::Node node(domain);
    client::Reader<safewalk::WalkPlan> plans(node);  // queued; taken below
    for (long n = 0; count < 0 || n < count;) {
      const std::optional<safewalk::WalkPlan> plan = plans.wait_for_sample(1s);
      if (!plan) continue;
      ++n;
      const safewalk::PlanSample* first = client::first_sample(*plan);
      std::printf("%s plan %llu for state %llu: %s, %zu samples, %zu footsteps", plan->robot_id().c_str(),
                  static_cast<unsigned long long>(plan->seq()), static_cast<unsigned long long>(plan->state_seq()),
                  client::to_string(plan->status()).c_str(), plan->samples().size(), plan->footsteps().size());
      if (first) std::printf(", jerk %.3f %.3f", first->jerk().x(), first->jerk().y());
      if (!plan->message().empty()) std::printf(" (%s)", plan->message().c_str());
      std::printf("\n");
      std::fflush(stdout);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_listener: %s\n", e.what());
    return 1;
  }
}
