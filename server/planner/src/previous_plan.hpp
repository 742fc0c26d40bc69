// The last published plan, read by the next period: its CoM stands for the
// linearization points (the normals of appendix C, the static obstacle
// halfspaces, the position goal's reference), and its stamp tells a robot
// whose clock went back.
#pragma once

#include "safewalk/planner/types.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::planner {

class PreviousPlan {
 public:
  /// Keeps a copy of `plan` (its buffers are reused: no allocation once sized).
  void keep(const Plan& plan) {
    plan_ = plan;
    has_ = !plan.samples.empty();
  }
  void forget() { has_ = false; }
  /// The plan kept, or nullptr when there is none with samples.
  const Plan* get() const { return has_ && !plan_.samples.empty() ? &plan_ : nullptr; }

  /// Its predicted CoM at absolute time t (its last sample beyond it, its
  /// first before it); `fallback` when there is no plan.
  Vec2 com_at(double t, double tau, const Vec2& fallback) const {
    const Plan* p = get();
    if (!p) return fallback;
    const double k = (t - p->samples.front().time) / tau;
    const int idx = std::clamp(static_cast<int>(std::lround(k)), 0, static_cast<int>(p->samples.size()) - 1);
    return p->samples[idx].com;
  }

 private:
  Plan plan_;
  bool has_ = false;
};

}  // namespace safewalk::planner
