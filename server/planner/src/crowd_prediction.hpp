// Crowd prediction: who is in the field of view (4.3), in which person slot,
// where they will be over the horizon (constant velocity, 4.9), and the
// linearization normals of their collision rows (C.7), all written into the
// period's PeriodData::people.
//
// Slots are stable across periods (a person keeps the slot of their id while
// in view), so that the active set remembered for a slot's rows carries to
// the next period. The number of slots only grows (doubling, bounded by
// crowd.max_people): the problems are sized by it.
#pragma once

#include "previous_plan.hpp"
#include "problem.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"

#include <cstdint>
#include <vector>

namespace safewalk::planner {

/// s.stamp - crowd.stamp: how old the observation is at the state's time, s.
double observation_age(const CrowdObservation& crowd, const RobotState& s);

/// Where person p of `crowd` is at the state's time (constant velocity from
/// the observation's stamp, 4.9).
Vec2 position_at_state(const Person& p, const CrowdObservation& crowd, const RobotState& s);

class CrowdPrediction {
 public:
  explicit CrowdPrediction(const PlannerConfig& config) : cfg_(config) {}

  /// Number of person slots (rows per sample of a collision level).
  int capacity() const { return capacity_; }

  /// Sets `capacity` free slots and sizes data.people for them.
  void resize(int capacity, PeriodData& data);

  /// Fills data.people and the uncertainties D_p, D_v (the observation's,
  /// else the configured ones) for the state `s` from `crowd`, observed at
  /// crowd.stamp. Returns true when the number of slots changed (more
  /// people in view than slots): the problems sized by it must be rebuilt.
  bool predict(const CrowdObservation& crowd, const RobotState& s, const PreviousPlan& previous, PeriodData& data);

  /// D_p at the state's time: the observation's (else the configured) D_p
  /// plus D_v times the observation's age (7.37), sample 0 of the horizon.
  double position_uncertainty_at_state(const CrowdObservation& crowd, const RobotState& s) const;
  /// D_v: the observation's, else the configured one.
  double velocity_uncertainty(const CrowdObservation& crowd) const {
    return crowd.velocity_uncertainty >= 0 ? crowd.velocity_uncertainty : cfg_.crowd.velocity_uncertainty;
  }

 private:
  /// Person radius: the observed one, the configured D_person when not positive.
  double radius_of(const Person& p) const { return p.radius > 0 ? p.radius : cfg_.robot.person_radius; }
  bool in_view(const Vec2& position, double r, const RobotState& s) const {
    return (position - s.com).norm() <= cfg_.crowd.fov + r;
  }
  bool grow_for(const CrowdObservation& crowd, const RobotState& s, PeriodData& data);
  int take_slot(std::uint32_t id, bool* seen_before);
  void predict_normals(const Person& p, const Vec2& pos_now, double r, bool seen_before, const RobotState& s,
                       const PreviousPlan& previous, double dp, double dv, PredictedPerson& q) const;

  PlannerConfig cfg_;
  int capacity_ = 0;
  std::vector<std::uint32_t> slot_ids_;
  std::vector<bool> slot_used_;
  std::vector<bool> keep_;  // scratch: slots taken this period
  std::vector<Vec2> positions_;  // scratch: the people at the state's time
};

}  // namespace safewalk::planner
