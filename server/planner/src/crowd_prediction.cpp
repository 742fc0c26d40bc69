#include "crowd_prediction.hpp"

#include "vec2.hpp"

#include <algorithm>

namespace safewalk::planner {
namespace {
constexpr int kMinGrownCapacity = 4;  // slots after the first growth (then doubling)
constexpr double kTimeEpsilon = 1e-9;  // s: times this close are the same sample time
const Vec2 kDefaultNormal(-1.0, 0.0);  // normal of a slot never linearized
}  // namespace

void CrowdPrediction::resize(int capacity, PeriodData& data) {
  const int N = cfg_.mpc.horizon_samples;
  capacity_ = capacity;
  slot_ids_.assign(capacity, 0);
  slot_used_.assign(capacity, false);
  data.people.assign(capacity, PredictedPerson{});
  for (auto& p : data.people) p.normals.assign(N + 1, kDefaultNormal);
}

double observation_age(const CrowdObservation& crowd, const RobotState& s) { return s.stamp - crowd.stamp; }

Vec2 position_at_state(const Person& p, const CrowdObservation& crowd, const RobotState& s) {
  return p.position + observation_age(crowd, s) * p.velocity;
}

double CrowdPrediction::position_uncertainty_at_state(const CrowdObservation& crowd, const RobotState& s) const {
  const double dp = crowd.position_uncertainty >= 0 ? crowd.position_uncertainty : cfg_.crowd.position_uncertainty;
  // (7.37) grows the radius by D_v per second of prediction; an observation
  // of age a has been predicted for a seconds at the state's time (sample 0).
  // An observation stamped after the state is not made more certain.
  return dp + velocity_uncertainty(crowd) * std::max(0.0, observation_age(crowd, s));
}

bool CrowdPrediction::predict(const CrowdObservation& crowd, const RobotState& s, const PreviousPlan& previous,
                              PeriodData& data) {
  const double dp = position_uncertainty_at_state(crowd, s);
  const double dv = velocity_uncertainty(crowd);
  data.position_uncertainty = dp;
  data.velocity_uncertainty = dv;
  // Everybody brought to the state's time once: the field of view, the
  // number of slots and the slots themselves use the same positions.
  positions_.clear();
  for (const Person& p : crowd.people) positions_.push_back(position_at_state(p, crowd, s));
  const bool resized = grow_for(crowd, s, data);
  // Keep slots of people still in view, free the others.
  keep_.assign(capacity_, false);
  for (std::size_t k = 0; k < crowd.people.size(); ++k) {
    const Person& p = crowd.people[k];
    const double r = radius_of(p);
    const Vec2& pos_now = positions_[k];
    if (!in_view(pos_now, r, s)) continue;
    bool seen_before = false;
    const int slot = take_slot(p.id, &seen_before);
    if (slot < 0) continue;  // capacity bound by max_people
    PredictedPerson& q = data.people[slot];
    q.active = true;
    q.id = p.id;
    q.position = pos_now;
    q.velocity = p.velocity;
    q.radius = r;
    predict_normals(p, pos_now, r, seen_before, s, previous, dp, dv, q);
  }
  for (int k = 0; k < capacity_; ++k) {
    if (!keep_[k]) {
      slot_used_[k] = false;
      data.people[k].active = false;
    }
  }
  return resized;
}

// Who is in the field of view (4.3): the body, at the state's time,
// intersects the FoV disc. More people than slots: the slots double (from
// kMinGrownCapacity), bounded by crowd.max_people.
bool CrowdPrediction::grow_for(const CrowdObservation& crowd, const RobotState& s, PeriodData& data) {
  int in_view_count = 0;
  for (std::size_t k = 0; k < crowd.people.size(); ++k)
    if (in_view(positions_[k], radius_of(crowd.people[k]), s)) ++in_view_count;
  if (in_view_count <= capacity_) return false;
  int cap = capacity_;
  while (cap < in_view_count) cap = std::max(2 * cap, kMinGrownCapacity);
  resize(std::min(cap, std::max(cfg_.crowd.max_people, 1)), data);
  return true;
}

// The slot of person `id` this period: the one it had (*seen_before), else
// the first free one; -1 when every slot is taken.
int CrowdPrediction::take_slot(std::uint32_t id, bool* seen_before) {
  int slot = -1;
  for (int k = 0; k < capacity_; ++k)
    if (slot_used_[k] && slot_ids_[k] == id && !keep_[k]) {
      slot = k;
      break;
    }
  *seen_before = slot >= 0;
  if (slot < 0)
    for (int k = 0; k < capacity_; ++k)
      if (!slot_used_[k] && !keep_[k]) {
        slot = k;
        break;
      }
  if (slot < 0) return -1;
  keep_[slot] = true;
  slot_used_[slot] = true;
  slot_ids_[slot] = id;
  return slot;
}

// Normals (C.7): from the previous plan's CoM at the same time; a person seen
// for the first time (or the first plan) uses the current normal, and so
// does a sample beyond the previous plan's end (its last CoM stands for it)
// that is in the disc. A sample where the previous plan itself entered the
// person's predicted disc (a mitigating plan may) cannot use the previous
// CoM: it can be on the far side of the person, and its normal would push
// the robot through the person instead of away. There the current CoM stands
// for c_i, against the person's prediction m_i at that sample:
// normal(c_0 - m_i) (normal(c_0 - m_0) would linearize a person walking past
// the robot as if they stayed beside it).
void CrowdPrediction::predict_normals(const Person& p, const Vec2& pos_now, double r, bool seen_before,
                                      const RobotState& s, const PreviousPlan& previous, double dp, double dv,
                                      PredictedPerson& q) const {
  const int N = cfg_.mpc.horizon_samples;
  const Plan* prev = previous.get();
  const Vec2 current = unit_or(s.com - pos_now, kDefaultNormal);
  for (int i = 1; i <= N; ++i) {
    const double t = i * cfg_.mpc.tau;
    const Vec2 m = pos_now + t * p.velocity;
    q.normals[i] = current;
    if (!seen_before || !prev) continue;
    const Vec2 c_prev = previous.com_at(s.stamp + t, cfg_.mpc.tau, s.com);
    const double D = cfg_.robot.robot_radius + r + dp + dv * t + cfg_.crowd.safety_margin;
    const bool covered = s.stamp + t <= prev->samples.back().time + kTimeEpsilon;  // else: its last sample
    if ((c_prev - m).norm() >= D) q.normals[i] = unit_or(c_prev - m, current);
    else if (covered) q.normals[i] = unit_or(s.com - m, current);
  }
}

}  // namespace safewalk::planner
