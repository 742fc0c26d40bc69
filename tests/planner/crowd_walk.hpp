// A walk at 0.5 m/s into an oncoming crowd (closed_loop.hpp's robot and
// crowd), the planner perceiving every person every period.
#pragma once

#include "closed_loop.hpp"

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace safewalk::planner::test {

/// Walks `periods` periods from rest against oncoming_crowd(persons, seed),
/// or until a plan has nothing to follow; every plan with its state. A
/// crowd the planner refuses throws std::invalid_argument (with its reason).
inline std::vector<LoopRecord> walk_into_crowd(Planner& planner, int persons, std::uint64_t seed, int periods) {
  planner.set_goal(velocity_goal(0.5));
  std::vector<Person> people = oncoming_crowd(persons, seed);
  RobotState s = standing_state();
  std::vector<LoopRecord> run;
  for (int k = 0; k < periods; ++k) {
    CrowdObservation o;
    o.seq = static_cast<std::uint64_t>(k);
    o.stamp = s.stamp;
    o.people = people;
    if (const std::string why = planner.set_crowd(o); !why.empty()) throw std::invalid_argument(why);
    const Plan& p = planner.plan(s);
    run.push_back({s, p});
    if (p.samples.size() < 2) break;  // nothing to follow: the walk ends
    advance(s, p, planner.config());
    for (Person& q : people) q.position += p.tau * q.velocity;  // the plan's period
  }
  return run;
}

}  // namespace safewalk::planner::test
