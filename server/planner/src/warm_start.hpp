// One hierarchy's problem, its solver and its warm-start memory.
//
// The memory is the active set of the hierarchy's last solve, kept per row
// tag (sample, kind, slot) rather than per row position, and its solution x.
// The next solve starts from them shifted by the samples and the steps
// elapsed since (a hierarchy may sit unused for periods while another one
// plans): the row of sample i takes the state of the remembered row of sample
// i + shift, the jerk u_i the remembered u_{i + shift} (the last one
// repeated), footstep j the remembered footstep j + foot_shift (the last one
// repeated).
#pragma once

#include "problem.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/solver/lexls.hpp"

#include <algorithm>
#include <memory>
#include <vector>

namespace safewalk::planner {

/// When a solve happens: the state's stamp and the start time of its support foot.
struct SolveClock {
  double stamp = 0.0;
  double step_start = 0.0;
};

class HierarchySolver {
 public:
  HierarchySolver(const PlannerConfig& config, Hierarchy hierarchy, int person_slots);

  const ProblemBuilder& builder() const { return *builder_; }

  /// Builds the problem from `data` with `active_horizon` constrained
  /// samples (stored in data.active_horizon) and solves it, warm-started
  /// from the memory shifted to `now`.
  const solver::Result& solve(PeriodData& data, int active_horizon, const SolveClock& now);

  /// Remembers the active set and x of `r`, a solve of this hierarchy at `now`.
  void remember(const solver::Result& r, const SolveClock& now);

  /// Sets the warm start from the memory shifted by `shift` samples and
  /// `foot_shift` footsteps; cold (every row inactive, x = 0) without memory
  /// or when shift is outside [0, N].
  void prepare_warm_start(int shift, int foot_shift);

  bool has_memory() const { return has_memory_; }
  const solver::ActiveSet& warm_set() const { return warm_set_; }
  const Eigen::VectorXd& warm_x() const { return warm_x_; }

 private:
  // Position of the row tagged (sample, kind, slot) in memory_. The slot
  // stride is person_slots + 1 (at least 1), while a footstep pin's slot is
  // its footstep 1..J: with fewer person slots than J, the pins of footstep
  // j + 1 (x) and of footstep j (y) share an entry, and the last one
  // remembered gives both their warm-start state.
  int index(int sample, int kind, int slot) const {
    return (sample * kNumRowKinds + kind) * std::max(1, builder_->person_slots() + 1) + slot;
  }
  int index(const RowTag& t, int sample) const { return index(sample, static_cast<int>(t.kind), t.slot); }

  std::unique_ptr<ProblemBuilder> builder_;
  solver::LexLsSolver solver_;
  double tau_ = 0.0;            // sampling period, s
  double step_duration_ = 0.0;  // T, s
  solver::ActiveSet warm_set_;
  Eigen::VectorXd warm_x_;
  std::vector<solver::Bound> memory_;  // active-set state of the last solve, by index(sample, kind, slot)
  bool has_memory_ = false;
  Eigen::VectorXd shift_buffer_;    // scratch of prepare_warm_start
  double memory_stamp_ = 0.0;       // state stamp of the remembered solve
  double memory_step_start_ = 0.0;  // start time of its support foot
};

}  // namespace safewalk::planner
