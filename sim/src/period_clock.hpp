// safewalk::sim (private) — the simulated clock of a run whose periods last
// the followed plan's tau (docs/safe_sqp.md: the control period is the
// plan's tau*).
//
// The time is an anchor plus a count of periods of one tau: `anchor + n tau`,
// re-anchored when a period of another tau begins. So a run of fixed tau
// has its period starts at exactly k tau (no rounding from summing), and a
// run whose tau changes accumulates each change once.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace safewalk::sim {

class PeriodClock {
 public:
  /// Tolerance on "the duration holds another whole period" (in periods).
  static constexpr double kPeriodEpsilon = 1e-9;

  /// The clock at 0, its periods `tau` long until told otherwise.
  explicit PeriodClock(double tau) : tau_(tau) {}

  /// The start of the current period, s.
  double now() const { return anchor_ + static_cast<double>(count_) * tau_; }
  /// The tau of the last period that ended (the initial tau before any).
  double tau() const { return tau_; }

  /// The current period lasted `tau` seconds: the clock moves to its end.
  void advance(double tau) {
    if (tau != tau_) {  // exact: a plan of the same tau keeps the anchor
      anchor_ = now();
      count_ = 0;
      tau_ = tau;
    }
    ++count_;
  }

  /// True when a period of the latest tau starting now would end past
  /// `duration` (the run's last period start; with a fixed tau: k =
  /// floor(duration / tau)).
  bool reached(double duration) const {
    const double left = std::max(0.0, (duration - anchor_) / tau_ + kPeriodEpsilon);
    return static_cast<double>(count_) >= std::floor(left);
  }

 private:
  double anchor_ = 0.0;
  std::uint64_t count_ = 0;
  double tau_;
};

}  // namespace safewalk::sim
