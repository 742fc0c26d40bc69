// safewalk::planner — the walking MPC behind one function: plan(state).
//
// One Planner per robot. It keeps the latest goal and crowd observation, the
// previous plan (warm start, linearization normals of appendix C, the plan to
// follow during an emergency stop) and its solver buffers, so that a control
// period does not allocate once the problem sizes have been seen.
#pragma once

#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"

#include <memory>
#include <string>

namespace safewalk::obstacles {
class ObstacleMap;
}

namespace safewalk::planner {

class Planner {
 public:
  /// Throws ConfigError when the configuration is inconsistent.
  explicit Planner(const PlannerConfig& config,
                   std::shared_ptr<const obstacles::ObstacleMap> map = nullptr);
  ~Planner();
  Planner(Planner&&) noexcept;
  Planner& operator=(Planner&&) noexcept;

  /// Stores the goal. Returns "" when accepted; otherwise the reason (naming
  /// the field), the previous goal is kept, and the next plan reports
  /// PLAN_INVALID_INPUT with that reason.
  std::string set_goal(const WalkGoal& goal);

  /// A goal that could not even be read (e.g. an enum out of range on the
  /// wire): reported like a goal set_goal refused. Every plan carries the
  /// latest goal's seq and fate (accepted / refused and why) until the next.
  void refuse_goal(std::uint64_t seq, const std::string& why);

  /// Stores the crowd observation (same contract as set_goal).
  std::string set_crowd(const CrowdObservation& crowd);

  /// Plans for `state`: always returns a plan whose state_seq is state.seq.
  /// A state that cannot be planned from (NaN, CoM outside the kinematic
  /// region, ...) gives PLAN_INVALID_INPUT with no samples and leaves the
  /// planner's memory untouched.
  const Plan& plan(const RobotState& state);

  /// Forgets goal, crowd and previous plan.
  void reset();

  /// The configuration; the reference stays valid for the planner's life,
  /// across reset().
  const PlannerConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace safewalk::planner
