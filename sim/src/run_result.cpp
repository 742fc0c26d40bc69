#include "safewalk/sim/run_result.hpp"

namespace safewalk::sim {

const char* to_string(RunResult::Outcome outcome) {
  switch (outcome) {
    case RunResult::Outcome::Completed: return "completed";
    case RunResult::Outcome::Collision: return "collision";
    case RunResult::Outcome::Failure: return "failure";
  }
  return "unknown";
}

std::optional<double> RunResult::anticipation_time() const {
  if (!failed()) return std::nullopt;
  if (first_alarm_time < 0.0 || first_alarm_time > failure_time) return 0.0;
  return failure_time - first_alarm_time;
}

}  // namespace safewalk::sim
