// Crowd observations that are not of the state's time: people brought
// forward to the state before the field of view is decided, the radius
// grown with the observation's age (7.37), and a stale observation planned
// as a passive-safety stop.
#include "closed_loop.hpp"
#include "crowd_prediction.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk::planner;
using namespace safewalk::planner::test;

namespace {

constexpr double kTolerance = 1e-12;

// One person ahead on the x axis at `x` (observed), walking at `vx`.
CrowdObservation one_person(double x, double vx, double stamp) {
  CrowdObservation o;
  o.seq = 1;
  o.stamp = stamp;
  Person p;
  p.id = 7;
  p.position = Vec2(x, 0.0);
  p.velocity = Vec2(vx, 0.0);
  p.radius = 0.5;
  o.people.push_back(p);
  return o;
}

int active_people(const PeriodData& data) {
  int n = 0;
  for (const PredictedPerson& q : data.people) n += q.active ? 1 : 0;
  return n;
}

}  // namespace

// Observed 5.2 m ahead (out of the 4 m + 0.5 m field of view), 0.4 s before
// the state, walking at 2 m/s towards the robot: at the state's time the
// person is 4.4 m ahead, in view, and gets a slot at that position.
TEST(CrowdAge, PersonBroughtIntoViewIsPlannedAgainst) {
  const PlannerConfig cfg = default_config();
  ASSERT_DOUBLE_EQ(cfg.crowd.fov, 4.0);
  RobotState s = standing_state();
  s.stamp = 10.0;
  const CrowdObservation o = one_person(s.com.x() + 5.2, -2.0, s.stamp - 0.4);
  CrowdPrediction prediction(cfg);
  PeriodData data;
  prediction.resize(0, data);
  PreviousPlan previous;
  prediction.predict(o, s, previous, data);
  ASSERT_EQ(active_people(data), 1);
  EXPECT_EQ(prediction.capacity(), static_cast<int>(data.people.size()));
  for (const PredictedPerson& q : data.people) {
    if (!q.active) continue;
    EXPECT_EQ(q.id, 7u);
    EXPECT_NEAR(q.position.x(), s.com.x() + 4.4, kTolerance);
  }
  // The reverse: observed in view, walking out of it by the state's time.
  const CrowdObservation away = one_person(s.com.x() + 4.4, 2.0, s.stamp - 0.4);
  prediction.predict(away, s, previous, data);
  EXPECT_EQ(active_people(data), 0);

  // The planner plans against that person: its plan is not the plan of an
  // empty crowd.
  Planner with(cfg), without(cfg);
  with.set_goal(velocity_goal(0.5));
  without.set_goal(velocity_goal(0.5));
  ASSERT_EQ(with.set_crowd(o), "");
  CrowdObservation empty = o;
  empty.people.clear();
  ASSERT_EQ(without.set_crowd(empty), "");
  const Plan& a = with.plan(s);
  const Plan& b = without.plan(s);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  double largest = 0.0;
  for (std::size_t i = 0; i < a.samples.size(); ++i)
    largest = std::max(largest, (a.samples[i].com - b.samples[i].com).norm());
  EXPECT_GT(largest, 1e-3) << "the person brought into view changed nothing";
}

// D(t) = D_robot + D_person + D_p + D_v t (7.37): an observation of age a
// has been predicted for a seconds at sample 0, so D_p grows by D_v a.
TEST(CrowdAge, RadiusGrowsWithTheObservationsAge) {
  PlannerConfig cfg = default_config();
  cfg.crowd.position_uncertainty = 0.05;
  cfg.crowd.velocity_uncertainty = 0.3;
  CrowdPrediction prediction(cfg);
  RobotState s = standing_state();
  s.stamp = 4.0;
  CrowdObservation o = one_person(s.com.x() + 2.0, 0.0, s.stamp - 0.25);
  o.position_uncertainty = 0.1;
  o.velocity_uncertainty = 0.2;
  EXPECT_NEAR(prediction.position_uncertainty_at_state(o, s), 0.1 + 0.2 * 0.25, kTolerance);
  PeriodData data;
  prediction.resize(0, data);
  PreviousPlan previous;
  prediction.predict(o, s, previous, data);
  EXPECT_NEAR(data.position_uncertainty, 0.1 + 0.2 * 0.25, kTolerance);
  EXPECT_NEAR(data.velocity_uncertainty, 0.2, kTolerance);
  // The radius at sample i: D_p + D_v (a + i tau).
  const double tau = cfg.mpc.tau;
  for (int i = 0; i <= cfg.mpc.horizon_samples; ++i)
    EXPECT_NEAR(data.position_uncertainty + data.velocity_uncertainty * i * tau, 0.1 + 0.2 * (0.25 + i * tau),
                kTolerance);
  // Not given by the observation: the configured D_p, D_v.
  o.position_uncertainty = -1.0;
  o.velocity_uncertainty = -1.0;
  EXPECT_NEAR(prediction.position_uncertainty_at_state(o, s), 0.05 + 0.3 * 0.25, kTolerance);
  // Fresh, or stamped after the state: no growth.
  o.stamp = s.stamp;
  EXPECT_NEAR(prediction.position_uncertainty_at_state(o, s), 0.05, kTolerance);
  o.stamp = s.stamp + 0.2;
  EXPECT_NEAR(prediction.position_uncertainty_at_state(o, s), 0.05, kTolerance);
}

TEST(CrowdAge, StaleCrowdIsAPassiveSafetyStopThatSaysSo) {
  const PlannerConfig cfg = default_config();
  ASSERT_DOUBLE_EQ(cfg.crowd.max_age, 0.5);
  Planner planner(cfg);
  planner.set_goal(velocity_goal(0.5));
  RobotState s = standing_state();
  ASSERT_EQ(planner.set_crowd(one_person(s.com.x() + 3.0, 0.0, s.stamp)), "");
  Plan last = planner.plan(s);
  ASSERT_EQ(last.status, PlanStatus::Walking) << last.message;
  // Up to 0.4 s after the observation: still in force.
  for (int k = 1; k <= 4; ++k) {
    advance(s, last, cfg);
    s.seq = k;
    last = planner.plan(s);
    ASSERT_NE(last.status, PlanStatus::EmergencyStop) << "at " << s.stamp << ": " << last.message;
  }
  while (s.stamp < 2.3 - 1e-9) {
    advance(s, last, cfg);
    ++s.seq;
    last = planner.plan(s);
    if (s.stamp > 0.5 + 1e-6) {
      ASSERT_EQ(last.status, PlanStatus::EmergencyStop) << "at " << s.stamp;
      ASSERT_FALSE(last.samples.empty());
    }
  }
  EXPECT_NE(last.message.find("crowd stale: observation 2.3 s old, crowd.max_age 0.5 s"), std::string::npos)
      << last.message;
  // The stop follows the last safe plan: the robot slows down.
  EXPECT_LT(last.samples.back().com_velocity.norm(), cfg.goal.stop_speed + 1e-6);
  // A fresh observation: planning again.
  ASSERT_EQ(planner.set_crowd(one_person(s.com.x() + 3.0, 0.0, s.stamp)), "");
  advance(s, last, cfg);
  ++s.seq;
  ASSERT_EQ(planner.set_crowd(one_person(s.com.x() + 3.0, 0.0, s.stamp)), "");
  const Plan& again = planner.plan(s);
  EXPECT_NE(again.status, PlanStatus::EmergencyStop) << again.message;
  EXPECT_EQ(again.message.find("crowd stale"), std::string::npos) << again.message;
  // An observation stamped ahead of the state (a clock that went back) is stale too.
  ASSERT_EQ(planner.set_crowd(one_person(s.com.x() + 3.0, 0.0, s.stamp + 5.0)), "");
  const Plan& ahead = planner.plan(s);
  EXPECT_EQ(ahead.status, PlanStatus::EmergencyStop);
  EXPECT_NE(ahead.message.find("ahead of the state"), std::string::npos) << ahead.message;
}

TEST(CrowdAge, NoCrowdEverIsNotStale) {
  Planner planner(default_config());
  planner.set_goal(velocity_goal(0.3));
  RobotState s = standing_state();
  s.stamp = 100.0;
  const Plan& p = planner.plan(s);
  EXPECT_EQ(p.status, PlanStatus::Walking) << p.message;
}
