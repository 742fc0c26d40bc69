#include "dds_driver.hpp"

#include "safewalk/client/convert.hpp"

#include <stdexcept>
#include <thread>

namespace safewalk::sim {

namespace {

using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

constexpr auto kPoll = std::chrono::milliseconds(20);  // stop-flag polling period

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

void DdsDriver::send_goal(const planner::WalkGoal& goal) {
  goals_->write(client::to_wire(goal, options_.robot_id));
  // The goal must be in the server's queue before the next state.
  (void)goals_->wait_for_acknowledgments(seconds(1.0));
}

void DdsDriver::send_crowd(const planner::CrowdObservation& crowd) { pending_crowd_ = crowd; }

bool DdsDriver::receive_until(std::uint64_t seq, double stamp, Clock::time_point deadline) {
  for (;;) {
    if (stop_) return false;
    const auto now = Clock::now();
    if (now >= deadline) return false;
    auto sample = plans_->wait_for_sample(std::min<Clock::duration>(deadline - now, kPoll));
    if (!sample || sample->robot_id() != options_.robot_id) continue;
    // Not an answer to a state of this run: a state not sent yet (a plan
    // left on the topic by an earlier run) or older than the plan we already have.
    if (sample->state_seq() > seq || (last_ && sample->state_seq() < last_->state_seq)) continue;
    if (sample->state_seq() == seq && sample->stamp() != stamp) continue;
    last_ = client::from_wire(*sample);
    last_plan_time_ = Clock::now();
    if (last_->state_seq == seq) return true;
  }
}

PlanReply DdsDriver::request_plan(const planner::RobotState& state) {
  PlanReply reply;
  Clock::time_point period_end;
  if (options_.realtime) {
    const auto period_start = start_ + seconds(static_cast<double>(state.seq) * options_.tau);
    std::this_thread::sleep_until(period_start);
    period_end = period_start + seconds(options_.tau);
  }
  if (pending_crowd_) {
    crowds_->write(client::to_wire(*pending_crowd_, options_.robot_id));
    (void)crowds_->wait_for_acknowledgments(seconds(1.0));  // crowd k before state k
    pending_crowd_.reset();
  }
  const auto sent = Clock::now();
  states_->write(client::to_wire(state, options_.robot_id));
  const auto silent_deadline = (options_.realtime ? last_plan_time_ : sent) + seconds(options_.plan_timeout);
  // Realtime waits for the first plan as long as lockstep does (the first
  // solve is the slowest), then re-anchors the 10 Hz clock on it.
  const bool first = !last_;
  const auto deadline =
      options_.realtime && !first ? std::min(period_end, silent_deadline) : silent_deadline;
  const bool answered = receive_until(state.seq, state.stamp, deadline);
  reply.wait_ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
  if (answered && options_.realtime && first)
    start_ = Clock::now() - seconds(static_cast<double>(state.seq + 1) * options_.tau);
  if (answered) {
    reply.status = PlanReply::Status::Fresh;
    reply.plan = &*last_;
    return reply;
  }
  if (stop_) {
    reply.status = PlanReply::Status::Error;
    reply.message = "stopped by a signal";
    return reply;
  }
  if (options_.realtime && last_ && Clock::now() < silent_deadline && last_->state_seq < state.seq) {
    reply.status = PlanReply::Status::Stale;
    reply.plan = &*last_;
    reply.sample_index = static_cast<int>(state.seq - last_->state_seq);
    reply.message = "late: following the plan of state " + std::to_string(last_->state_seq);
    return reply;
  }
  reply.status = PlanReply::Status::Silent;
  reply.message = "no plan within " + std::to_string(options_.plan_timeout) + " s";
  return reply;
}

}  // namespace safewalk::sim
