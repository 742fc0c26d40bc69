// What the DDS listeners hand to the planning thread, bounded whatever the
// rate of the writers: the newest state of the robot, and the latest goal
// and crowd received before it and after it (Inbox); and which DDS writer
// owns a topic of the robot (WriterGate).
#pragma once

#include "sourced_reader.hpp"

#include "safewalk.h"

#include <chrono>
#include <cstdint>
#include <optional>
#include <utility>

namespace safewalk::service {

using SteadyClock = std::chrono::steady_clock;

/// At most one state, and one goal and one crowd on each side of it: five
/// samples, however many arrive. A state replaces a waiting one (counted in
/// states_skipped): the planner answers the newest state, with the latest
/// goal and crowd received before it. A goal or crowd replaces a waiting one
/// on its side of the state (counted in inputs_skipped).
class Inbox {
 public:
  struct Batch {
    std::optional<safewalk::WalkGoal> goal;
    std::optional<safewalk::CrowdObservation> crowd;
    std::optional<safewalk::RobotState> state;  ///< planned after goal and crowd are applied
  };

  void put(safewalk::RobotState&& s) {
    if (state_) {
      ++states_skipped_;
      // What came after the skipped state came before this one.
      if (goal_after_) replace(goal_, std::move(*goal_after_));
      if (crowd_after_) replace(crowd_, std::move(*crowd_after_));
      goal_after_.reset();
      crowd_after_.reset();
    }
    state_ = std::move(s);
  }
  void put(safewalk::WalkGoal&& g) { replace(state_ ? goal_after_ : goal_, std::move(g)); }
  void put(safewalk::CrowdObservation&& c) { replace(state_ ? crowd_after_ : crowd_, std::move(c)); }

  bool empty() const { return !state_ && !goal_ && !crowd_; }

  /// Everything up to the waiting state; what came after it waits on.
  Batch take() {
    Batch b{std::move(goal_), std::move(crowd_), std::move(state_)};
    goal_ = std::move(goal_after_);
    crowd_ = std::move(crowd_after_);
    state_.reset();
    goal_after_.reset();
    crowd_after_.reset();
    return b;
  }

  std::uint64_t states_skipped() const { return states_skipped_; }
  std::uint64_t inputs_skipped() const { return inputs_skipped_; }

 private:
  template <class T>
  void replace(std::optional<T>& slot, T&& sample) {
    if (slot) ++inputs_skipped_;
    slot = std::move(sample);
  }

  std::optional<safewalk::RobotState> state_;
  std::optional<safewalk::WalkGoal> goal_, goal_after_;
  std::optional<safewalk::CrowdObservation> crowd_, crowd_after_;
  std::uint64_t states_skipped_ = 0, inputs_skipped_ = 0;
};

/// One writer of a topic of the robot is planned from: the first one that
/// writes. Another writer's samples are refused while the owner is alive
/// (matched, and written within `timeout`); once it is not, the next writer
/// that writes owns the topic.
class WriterGate {
 public:
  enum class Verdict : std::uint8_t {
    Owner,            ///< the owner's sample: use it
    Intruder,         ///< another writer's sample: refuse it
    IntruderStarted,  ///< the same, and the first of a conflict: report it
  };

  /// `timeout` <= 0: an owner is alive until it is unmatched.
  explicit WriterGate(SteadyClock::duration timeout) : timeout_(timeout) {}

  Verdict admit(const WriterId& writer, SteadyClock::time_point now) {
    if (!owner_ || !alive(owner_last_, now)) {
      owner_ = writer;
      owner_last_ = now;
      return Verdict::Owner;
    }
    if (writer == *owner_) {
      owner_last_ = now;
      return Verdict::Owner;
    }
    ++refused_;
    const bool started = !in_conflict(now) || writer != intruder_;
    intruder_ = writer;
    intruder_last_ = now;
    intruding_ = true;
    return started ? Verdict::IntruderStarted : Verdict::Intruder;
  }

  /// A writer is no longer matched: an owner so is gone at once. True when it was the owner.
  bool unmatched(const WriterId& writer) {
    if (!owner_ || writer != *owner_) return false;
    owner_.reset();
    return true;
  }

  /// Another writer wrote within the timeout.
  bool in_conflict(SteadyClock::time_point now) const { return intruding_ && alive(intruder_last_, now); }
  const std::optional<WriterId>& owner() const { return owner_; }
  const WriterId& intruder() const { return intruder_; }
  std::uint64_t refused() const { return refused_; }

 private:
  bool alive(SteadyClock::time_point last, SteadyClock::time_point now) const {
    return timeout_ <= SteadyClock::duration::zero() || now - last <= timeout_;
  }

  SteadyClock::duration timeout_;
  std::optional<WriterId> owner_;
  SteadyClock::time_point owner_last_;
  WriterId intruder_;
  SteadyClock::time_point intruder_last_;
  bool intruding_ = false;
  std::uint64_t refused_ = 0;
};

}  // namespace safewalk::service
