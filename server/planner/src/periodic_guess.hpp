// The guess (8.2)-(8.3) of a periodic walk (Bohórquez Dorante, 2018,
// section 8.3.3): the problem one cycle of steps back, taken whole for this
// one when the two are the same up to a rotation and a translation. One
// rule for the fixed-timing solvers' memories (warm_start.cpp,
// PeriodicGuess::FourStepsCertified) and Safe SQP's (sqp.cpp).
#pragma once

#include <vector>

namespace safewalk::planner {

/// Steps of the walk's cycle: two physical steps (left, right) in the
/// thesis; four when the feet's yaws alternate between two values, as the
/// Safe SQP walk alone at table 8.9's boxes does (docs/safe_sqp.md).
constexpr int kTwoStepCycle = 2;
constexpr int kFourStepCycle = 4;
/// m, m/s, m/s^2, rad: the largest difference of the signatures (state
/// relative to the support foot, reference velocity, heading) of two
/// problems whose guess is taken for the other, the solver then certifying
/// it (solver::WarmStart::certify). Of 1e-3, 5e-3, 1e-2 and 2e-2, 1e-2 gave
/// the Safe SQP walk the fewest changes (decisions.md).
constexpr double kCycleMatchTolerance = 1e-2;

/// The entry of `ring` (a ring of one entry per period, `next` its slot for
/// the next one) nearer in signature to the current problem among those one
/// two-step and one four-step cycle old, no older than `max_age` entries;
/// `distance(entry)` is its signature's distance, negative when it is not
/// the same problem. Of two at the same distance, the older. nullptr when
/// none is within kCycleMatchTolerance.
template <class Entry, class Distance>
const Entry* nearest_cycle_entry(const std::vector<Entry>& ring, int next, int samples_per_step, int max_age,
                                 Distance distance) {
  const int size = static_cast<int>(ring.size());
  const Entry* best = nullptr;
  double best_distance = kCycleMatchTolerance;
  for (int steps = kTwoStepCycle; steps <= kFourStepCycle; steps += kTwoStepCycle) {
    const int age = steps * samples_per_step;
    if (age > max_age || age > size) break;
    const Entry& e = ring[static_cast<std::size_t>((next + size - age) % size)];
    const double d = distance(e);
    if (d >= 0.0 && d <= best_distance) {
      best = &e;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace safewalk::planner
