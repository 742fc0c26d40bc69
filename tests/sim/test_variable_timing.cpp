// The simulator follows each plan's timing: a scripted planner answers with
// plans of tau 0.08 s then 0.12 s and rotated footsteps; the plant's states
// are the exact integration of those jerks over those taus (integrated here,
// independently of the plant), the feet switch when the planned support
// durations end, the support's yaw is the plan's, the clock and the log
// advance by each plan's tau and a run lasts its scenario's duration.
#include "safewalk/sim/driver.hpp"
#include "safewalk/sim/perception.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>
#include <vector>

using namespace safewalk::sim;
using nlohmann::json;
using safewalk::planner::Plan;
using safewalk::planner::PlanSample;
using safewalk::planner::RobotState;

namespace {

constexpr double kShortTau = 0.08;     // s, the plans' tau before kSwitchTime
constexpr double kLongTau = 0.12;      // s, after it
constexpr double kSwitchTime = 0.8;    // s: 10 periods of kShortTau
constexpr double kFirstStep = 0.8;     // s, the first support's planned duration
constexpr double kLaterStep = 0.6;     // s, every later step: 5 periods of kLongTau
constexpr double kTurn = 0.2;          // rad, each new foot's yaw over the previous one's
constexpr double kStepAcross = 0.16;   // m, the new foot's lateral offset in the support's frame
constexpr double kDuration = 2.0;      // s = 10 x 0.08 + 10 x 0.12
constexpr double kTimeEps = 1e-9;      // s
constexpr double kStateEps = 1e-12;    // m, m/s, m/s^2: exact integration, rounding only
constexpr int kPlanSamples = 6;        // samples per scripted plan

double tau_at(double t) { return t < kSwitchTime - kTimeEps ? kShortTau : kLongTau; }

// A deterministic jerk that keeps the robot near its start (m/s^3).
Vec2 jerk_of(std::uint64_t seq) {
  const double k = static_cast<double>(seq);
  return Vec2(0.3 * std::sin(1.3 * k), 0.2 * std::cos(0.7 * k));
}

// Answers every state with a plan of tau_at(stamp): the jerk held over its
// samples (integrated with that tau), the support foot with its planned
// duration and the next foot rotated by kTurn from it; every plan carries
// SqpStats derived from its seq.
class TimingDriver final : public PlanDriver {
 public:
  void send_goal(const safewalk::planner::WalkGoal&) override {}
  void send_crowd(const safewalk::planner::CrowdObservation&) override {}
  PlanReply request_plan(const RobotState& state) override {
    states.push_back(state);
    plan_ = Plan();
    plan_.state_seq = state.seq;
    plan_.stamp = state.stamp;
    plan_.status = safewalk::planner::PlanStatus::Walking;
    plan_.tau = tau_at(state.stamp);
    PlanSample s;
    s.time = state.stamp;
    s.com = state.com;
    s.com_velocity = state.com_velocity;
    s.com_acceleration = state.com_acceleration;
    s.jerk = jerk_of(state.seq);
    plan_.samples.push_back(s);
    ComState x{state.com, state.com_velocity, state.com_acceleration};
    for (int i = 1; i < kPlanSamples; ++i) {
      x = integrate_jerk(x, s.jerk, plan_.tau);
      PlanSample n = s;
      n.time = state.stamp + plan_.tau * i;
      n.com = x.position;
      n.com_velocity = x.velocity;
      n.com_acceleration = x.acceleration;
      plan_.samples.push_back(n);
    }
    Footstep support = state.support;
    support.duration = support.start_time < kSwitchTime - kTimeEps ? kFirstStep : kLaterStep;
    Footstep next;
    next.side = safewalk::planner::other(support.side);
    next.theta = support.theta + kTurn;
    const double across = support.side == safewalk::planner::Side::Left ? -kStepAcross : kStepAcross;
    next.position = support.position + Vec2(-std::sin(support.theta), std::cos(support.theta)) * across;
    next.start_time = support.start_time + support.duration;
    next.duration = kLaterStep;
    plan_.footsteps = {support, next};
    plan_.sqp.method = "safe";
    plan_.sqp.newton_iterations = static_cast<std::uint32_t>(1 + state.seq % 4);
    plan_.sqp.first_feasible_iteration = static_cast<std::int32_t>(state.seq % 3);
    plan_.sqp.relaxed = state.seq % 5 == 0;
    plan_.sqp.factorizations = static_cast<std::uint32_t>(state.seq);
    plan_.sqp.factorization_lower_bound = static_cast<std::uint32_t>(state.seq / 2);
    plan_.sqp.termination = "feasible";
    plan_.sqp.qp_ms = 0.25;
    plan_.sqp.total_ms = 0.5;
    PlanReply reply;
    reply.status = PlanReply::Status::Fresh;
    reply.plan = &plan_;
    return reply;
  }
  std::string name() const override { return "timing"; }

  std::vector<RobotState> states;

 private:
  Plan plan_;
};

// The world with the constraint checks out of the way: the scripted feet are
// not placed for balance, and this test is about time.
WorldOptions timing_options() {
  WorldOptions o;
  o.constraint_tolerance = 10.0;
  return o;
}

Scenario standing(double duration) { return make_walk_scenario(Vec2(0.3, 0.0), duration); }

std::vector<json> lines_of(const std::string& text) {
  std::vector<json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(json::parse(line));
  return lines;
}

}  // namespace

TEST(VariableTiming, PlantIntegratesEachPlansJerkOverItsTau) {
  TimingDriver driver;
  World world(standing(kDuration), safewalk::planner::PlannerConfig(), timing_options());
  const RunResult r = world.run(driver);
  ASSERT_EQ(r.outcome, RunResult::Outcome::Completed) << r.failure_detail;
  ASSERT_EQ(driver.states.size(), 20u);  // 10 periods of 0.08 s, 10 of 0.12 s
  EXPECT_NEAR(r.end_time, kDuration, kTimeEps);

  // The test's own integration of c, c_dot, c_ddot under each constant jerk.
  Vec2 c = Vec2::Zero(), v = Vec2::Zero(), a = Vec2::Zero();
  double t = 0.0;
  for (std::size_t k = 0; k < driver.states.size(); ++k) {
    const RobotState& s = driver.states[k];
    EXPECT_NEAR(s.stamp, t, kTimeEps) << "state " << k;
    EXPECT_LE((s.com - c).norm(), kStateEps) << "state " << k;
    EXPECT_LE((s.com_velocity - v).norm(), kStateEps) << "state " << k;
    EXPECT_LE((s.com_acceleration - a).norm(), kStateEps) << "state " << k;
    const double dt = tau_at(s.stamp);
    const Vec2 j = jerk_of(s.seq);
    c += v * dt + a * (dt * dt / 2.0) + j * (dt * dt * dt / 6.0);
    v += a * dt + j * (dt * dt / 2.0);
    a += j * dt;
    t += dt;
  }
  EXPECT_LE((r.final_com.position - c).norm(), kStateEps);
  EXPECT_LE((r.final_com.velocity - v).norm(), kStateEps);
  // sum |j|^2 tau with each period's own tau
  double jerk_integral = 0.0;
  for (const auto& s : driver.states) jerk_integral += jerk_of(s.seq).squaredNorm() * tau_at(s.stamp);
  EXPECT_NEAR(r.jerk_squared_integral, jerk_integral, 1e-12);
  ASSERT_TRUE(r.plan_tau_min && r.plan_tau_max);
  EXPECT_EQ(*r.plan_tau_min, kShortTau);
  EXPECT_EQ(*r.plan_tau_max, kLongTau);
}

TEST(VariableTiming, FeetSwitchAtThePlannedDurationsWithThePlansYaw) {
  TimingDriver driver;
  World world(standing(kDuration), safewalk::planner::PlannerConfig(), timing_options());
  const RunResult r = world.run(driver);
  ASSERT_EQ(r.outcome, RunResult::Outcome::Completed) << r.failure_detail;
  // Touch-downs at 0.8 (the first step: 10 x 0.08), 1.4 and 2.0 (5 x 0.12 each).
  const std::vector<double> touch_downs = {0.0, 0.8, 1.4};
  std::vector<double> seen;
  double theta = 0.0;
  for (const auto& s : driver.states) {
    if (seen.empty() || std::abs(s.support.start_time - seen.back()) > kTimeEps) {
      seen.push_back(s.support.start_time);
      if (seen.size() > 1) theta += kTurn;
    }
    EXPECT_NEAR(s.support.theta, theta, 1e-12) << "state at " << s.stamp;
    EXPECT_NEAR(s.step_elapsed, s.stamp - s.support.start_time, kTimeEps) << "state at " << s.stamp;
  }
  ASSERT_EQ(seen.size(), touch_downs.size());
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_NEAR(seen[i], touch_downs[i], kTimeEps);
  // The period [1.88, 2.0] ends the third step: the run ends on the fourth foot.
  EXPECT_NEAR(r.final_support.start_time, 2.0, kTimeEps);
  EXPECT_NEAR(r.final_support.theta, 3 * kTurn, 1e-12);
}

TEST(VariableTiming, RunLastsItsDurationInSeconds) {
  // Periods of 0.12 s only (after kSwitchTime from the start): a duration
  // of 1.0 s holds 8 whole periods; the last state is at 0.96 s.
  struct LongDriver final : PlanDriver {
    TimingDriver inner;
    void send_goal(const safewalk::planner::WalkGoal& g) override { inner.send_goal(g); }
    void send_crowd(const safewalk::planner::CrowdObservation& c) override { inner.send_crowd(c); }
    PlanReply request_plan(const RobotState& state) override {
      RobotState shifted = state;
      shifted.stamp = state.stamp + kSwitchTime;  // tau_at gives kLongTau
      PlanReply reply = inner.request_plan(shifted);
      plan = *reply.plan;
      plan.stamp = state.stamp;
      for (auto& s : plan.samples) s.time -= kSwitchTime;
      reply.plan = &plan;
      return reply;
    }
    std::string name() const override { return "long"; }
    Plan plan;
  } driver;
  World world(standing(1.0), safewalk::planner::PlannerConfig(), timing_options());
  const RunResult r = world.run(driver);
  ASSERT_EQ(r.outcome, RunResult::Outcome::Completed) << r.failure_detail;
  EXPECT_EQ(r.states_sent, 8u);
  EXPECT_NEAR(r.end_time, 8 * kLongTau, kTimeEps);
  EXPECT_LE(r.end_time, 1.0);
  EXPECT_GT(r.end_time + kLongTau, 1.0);
}

TEST(VariableTiming, LogCarriesEachPeriodsTauAndThePlansSqpStats) {
  TimingDriver driver;
  safewalk::planner::PlannerConfig config;
  World world(standing(kDuration), config, timing_options());
  std::ostringstream text;
  RunLogWriter log(text);
  (void)world.run(driver, &log);
  const auto lines = lines_of(text.str());
  ASSERT_EQ(lines.size(), 1u + 21u + 1u);
  const json& h = lines[0];
  EXPECT_EQ(h["version"], 3);
  EXPECT_EQ(h["timing"]["tau_min"], config.mpc.tau_min);
  EXPECT_EQ(h["timing"]["tau_max"], config.mpc.tau_max);
  EXPECT_EQ(h["timing"]["step_duration_interval"], config.mpc.step_duration_interval);
  EXPECT_EQ(h["timing"]["step_rotation_interval"], config.mpc.step_rotation_interval);
  EXPECT_EQ(h["timing"]["sqp_method"], "safe");
  EXPECT_EQ(h["timing"]["sqp_warm_start"], "shifted");
  EXPECT_EQ(h["timing"]["sqp_tolerance"], config.sqp.tolerance);
  EXPECT_EQ(h["timing"]["sqp_max_iterations"], config.sqp.max_iterations);
  for (std::size_t i = 1; i + 1 < 21u; ++i) {
    const json& s = lines[i];
    const json& next = lines[i + 1];
    const double tau = tau_at(s["t"].get<double>());
    EXPECT_EQ(s["tau"], tau) << "line " << i;
    EXPECT_NEAR(next["t"].get<double>() - s["t"].get<double>(), tau, kTimeEps) << "line " << i;
    const std::uint64_t seq = s["seq"];
    ASSERT_TRUE(s["sqp"].is_object()) << "line " << i;
    EXPECT_EQ(s["sqp"]["method"], "safe");
    EXPECT_EQ(s["sqp"]["newton_iterations"], 1 + seq % 4);
    EXPECT_EQ(s["sqp"]["first_feasible_iteration"], static_cast<int>(seq % 3));
    EXPECT_EQ(s["sqp"]["relaxed"], seq % 5 == 0);
    EXPECT_EQ(s["sqp"]["factorizations"], seq);
    EXPECT_EQ(s["sqp"]["factorization_lower_bound"], seq / 2);
    EXPECT_EQ(s["sqp"]["termination"], "feasible");
    EXPECT_EQ(s["sqp"]["qp_ms"], 0.25);
    EXPECT_EQ(s["sqp"]["total_ms"], 0.5);
    EXPECT_EQ(s["support"]["theta"], driver.states[i - 1].support.theta);
  }
  EXPECT_TRUE(lines[21]["sqp"].is_null());  // the last state: no plan
  EXPECT_TRUE(lines[21]["tau"].is_null());
  EXPECT_NEAR(lines[21]["t"].get<double>(), kDuration, kTimeEps);
  // The summary's SQP aggregates over the 20 fresh plans (seq 0..19).
  const json& summary = lines[22];
  EXPECT_EQ(summary["sqp_iterations_max"], 4);
  EXPECT_EQ(summary["sqp_first_feasible_max"], 2);
  EXPECT_EQ(summary["sqp_relaxed"], 4);             // seq 0, 5, 10, 15
  EXPECT_EQ(summary["sqp_factorizations_p50"], 9.5);  // median of 0..19
}

TEST(VariableTiming, StalePlanIsFollowedAtItsOwnTau) {
  // A plan of tau 0.12 answering the state at 1.0 s, ending at rest (no
  // continuation): the period at 1.0 + 3 x 0.12 follows its sample 3.
  Plan plan;
  plan.state_seq = 7;
  plan.stamp = 1.0;
  plan.tau = kLongTau;
  for (int i = 0; i < kPlanSamples; ++i) {
    PlanSample s;
    s.time = plan.stamp + i * plan.tau;
    plan.samples.push_back(s);
  }
  plan.footsteps.push_back(Footstep{});
  LastPlan last;
  last.keep(plan);
  EXPECT_EQ(last.follow(1.0 + 3 * kLongTau).sample_index, 3);
  EXPECT_EQ(last.follow(1.0 + 1 * kLongTau).sample_index, 1);
  // Past its end it stands on the last sample.
  const PlanReply after = last.follow(1.0 + 9 * kLongTau);
  EXPECT_EQ(after.sample_index, kPlanSamples - 1);
  EXPECT_TRUE(after.standing);

  // With a continuation (from samples[1], at stamp + tau): the period at
  // stamp + tau + 2 x tau follows the continuation's sample 2.
  plan.samples[kPlanSamples - 1].com_velocity = Vec2(0.5, 0.0);  // ends moving
  plan.stop_samples = plan.samples;
  plan.stop_samples.erase(plan.stop_samples.begin());
  plan.stop_samples.back().com_velocity = Vec2::Zero();
  plan.stop_footsteps = plan.footsteps;
  last.keep(plan);
  ASSERT_TRUE(last.has_continuation());
  const PlanReply cont = last.follow(1.0 + 3 * kLongTau);
  EXPECT_EQ(cont.plan->tau, kLongTau);
  EXPECT_EQ(cont.sample_index, 2);
}

TEST(VariableTiming, PerceptionLatencyCountsByPeriodStarts) {
  // Periods of 0.08 s then 0.12 s; a latency of 0.2 s reports the world of
  // the period start nearest t - 0.2 (the older of two as near).
  PerceptionParams params;
  params.range = 100.0;
  params.sensor.latency = 0.2;
  Sensor sensor(params, 1, 0.5, nullptr, 0.0, 0.0, kPlanSamples);
  std::vector<double> starts;
  for (double t = 0.0; t < kDuration - kTimeEps; t += tau_at(t)) starts.push_back(t);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const double t = starts[k];
    Person p;
    p.id = 1;
    p.position = Vec2(static_cast<double>(k), 0.0);  // where the person was tells the period
    const SensedCrowd seen = sensor.observe(t, Vec2::Zero(), {p});
    double expected = starts[0];
    for (std::size_t j = 0; j <= k; ++j)
      if (std::abs(starts[j] - (t - 0.2)) < std::abs(expected - (t - 0.2)) - kTimeEps) expected = starts[j];
    EXPECT_NEAR(seen.stamp, expected, kTimeEps) << "period at " << t;
    ASSERT_EQ(seen.people.size(), 1u);
    const auto period = static_cast<std::size_t>(seen.people[0].position.x());
    EXPECT_NEAR(starts[period], expected, kTimeEps) << "period at " << t;
  }
}
