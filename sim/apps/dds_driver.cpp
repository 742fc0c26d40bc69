#include "dds_driver.hpp"

#include "safewalk/client/convert.hpp"

#include <algorithm>
#include <stdexcept>
#include <thread>

namespace safewalk::sim {

namespace {

using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

constexpr auto kPoll = std::chrono::milliseconds(20);  // stop-flag polling period
constexpr double kLockstepAckWait = 1.0;  // s: lockstep waits this long for the server's acknowledgment
// Share of the realtime period an acknowledgment may take (the rest is the
// planner's): 30 ms of 100 ms; a live server acknowledges within about 1 ms.
constexpr double kRealtimeAckShare = 0.3;

}  // namespace

DdsDriver::DdsDriver(const DdsDriverOptions& options, const std::atomic<bool>& stop)
    : options_(options), stop_(stop) {
  node_ = std::make_unique<client::Node>(
      options_.domain_id, client::NodeOptions{options_.qos_file, options_.security_dir, options_.robot_id});
  goals_ = std::make_unique<client::Writer<safewalk::WalkGoal>>(*node_);
  crowds_ = std::make_unique<client::Writer<safewalk::CrowdObservation>>(*node_);
  states_ = std::make_unique<client::Writer<safewalk::RobotState>>(*node_);
  plans_ = std::make_unique<client::Reader<safewalk::WalkPlan>>(*node_);
  const auto deadline = Clock::now() + seconds(options_.discovery_timeout);
  auto matched_all = [&] {
    return states_->matched() > 0 && crowds_->matched() > 0 && goals_->matched() > 0 &&
           plans_->matched() > 0;
  };
  while (!matched_all()) {
    if (stop_) throw std::runtime_error("stopped while looking for the planner");
    if (Clock::now() >= deadline)
      throw std::runtime_error("no planner found on domain " + std::to_string(options_.domain_id) +
                               " within " + std::to_string(options_.discovery_timeout) +
                               " s (is safewalk-server running with the same --domain?)");
    std::this_thread::sleep_for(kPoll);
  }
  // Plans are TRANSIENT_LOCAL: the last plan of an earlier run arrives on
  // matching. Give it a moment, then drop whatever came before our first state.
  const auto settle = Clock::now() + std::chrono::milliseconds(300);
  while (plans_->queued() == 0 && Clock::now() < settle) std::this_thread::sleep_for(kPoll);
  while (plans_->take()) {
  }
  start_ = Clock::now();
  last_plan_time_ = start_;
}

DdsDriver::~DdsDriver() = default;

bool DdsDriver::planner_lost() const {
  return options_.realtime && last_.has() && Clock::now() - last_plan_time_ >= seconds(options_.silence_timeout);
}

template <class W>
void DdsDriver::wait_acknowledged(const W& writer, Clock::time_point realtime_limit) const {
  if (!options_.realtime) {
    (void)writer.wait_for_acknowledgments(seconds(kLockstepAckWait));
    return;
  }
  if (planner_lost()) return;
  const auto now = Clock::now();
  if (now < realtime_limit) (void)writer.wait_for_acknowledgments(realtime_limit - now);
}

double DdsDriver::period_tau() const { return last_.has() ? last_.main().tau : options_.tau; }

void DdsDriver::send_goal(const planner::WalkGoal& goal) {
  goals_->write(client::to_wire(goal, options_.robot_id));
  // The goal must be in the server's queue before the next state.
  wait_acknowledged(*goals_, Clock::now() + seconds(kRealtimeAckShare * period_tau()));
}

void DdsDriver::send_crowd(const planner::CrowdObservation& crowd) { pending_crowd_ = crowd; }

bool DdsDriver::answers_our_state(const safewalk::WalkPlan& plan, std::uint64_t seq) const {
  if (plan.robot_id() != options_.robot_id || plan.state_seq() > seq) return false;
  if (last_.has() && plan.state_seq() < last_.main().state_seq) return false;
  return std::any_of(sent_.begin(), sent_.end(), [&](const auto& s) {
    return s.first == plan.state_seq() && s.second == plan.stamp();
  });
}

bool DdsDriver::receive_until(std::uint64_t seq, double stamp, Clock::time_point deadline) {
  for (;;) {
    if (stop_) return false;
    const auto now = Clock::now();
    if (now >= deadline) return false;
    auto sample = plans_->wait_for_sample(std::min<Clock::duration>(deadline - now, kPoll));
    // Not an answer to a state of this run: a state not sent yet (a plan
    // left on the topic by an earlier run) or older than the plan we already have.
    if (!sample || !answers_our_state(*sample, seq)) continue;
    last_.keep(client::from_wire(*sample));
    last_plan_time_ = Clock::now();
    if (last_.main().state_seq == seq && last_.main().stamp == stamp) return true;
  }
}

PlanReply DdsDriver::request_plan(const planner::RobotState& state) {
  PlanReply reply;
  Clock::time_point period_start, period_end;
  // The period's length is known when its plan comes: until then, the last
  // plan's tau (the configured one before any plan).
  const double tau = period_tau();
  if (options_.realtime) {
    period_start = start_ + seconds(state.stamp);
    std::this_thread::sleep_until(period_start);
    period_end = period_start + seconds(tau);
    reply.lateness_ms = std::max(0.0, std::chrono::duration<double, std::milli>(Clock::now() - period_start).count());
  }
  if (pending_crowd_) {
    crowds_->write(client::to_wire(*pending_crowd_, options_.robot_id));
    wait_acknowledged(*crowds_, period_start + seconds(kRealtimeAckShare * tau));  // crowd k before state k
    pending_crowd_.reset();
  }
  const auto sent = Clock::now();
  sent_.emplace_back(state.seq, state.stamp);
  if (sent_.size() > kSentStates) sent_.pop_front();
  states_->write(client::to_wire(state, options_.robot_id));
  // Realtime waits for the first plan as long as lockstep does (the first
  // solve is the slowest), then re-anchors the schedule on it: the next
  // period starts when this one's plan came.
  const bool first = !last_.has();
  const auto deadline = options_.realtime && !first ? period_end : sent + seconds(options_.plan_timeout);
  const bool answered = receive_until(state.seq, state.stamp, deadline);
  reply.wait_ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
  if (answered && options_.realtime && first)
    start_ = Clock::now() - seconds(state.stamp + last_.main().tau);
  if (answered) {
    reply.status = PlanReply::Status::Fresh;
    reply.plan = &last_.main();
    return reply;
  }
  if (stop_) {
    reply.status = PlanReply::Status::Error;
    reply.message = "stopped by a signal";
    return reply;
  }
  if (options_.realtime && last_.has()) {
    const double lateness = reply.lateness_ms;
    reply = last_.follow(state.stamp);
    reply.lateness_ms = lateness;
    reply.wait_ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
    reply.planner_lost = planner_lost();
    if (reply.planner_lost)
      reply.message = "no plan for " + std::to_string(std::chrono::duration<double>(Clock::now() - last_plan_time_).count()) +
                      " s (silence timeout " + std::to_string(options_.silence_timeout) + " s): " + reply.message;
    return reply;
  }
  reply.status = PlanReply::Status::Silent;
  reply.message = "no plan within " + std::to_string(options_.plan_timeout) + " s";
  return reply;
}

}  // namespace safewalk::sim
