// safewalk-sim's driver: the planning service over DDS (safewalk::client).
//
// At start, plans already published (TRANSIENT_LOCAL: an earlier run's
// last plan) are dropped; a plan answers state k when its state_seq is k and
// its stamp the state's; plans for states not sent yet are ignored.
// Lockstep (default): each request publishes the buffered crowd observation,
// waits until the server acknowledged it, publishes the state and waits for
// the plan with that state_seq (older plans are dropped) up to plan_timeout.
// Realtime: the period of a state starts at wall time T0 + the state's stamp
// (the simulated clock, whose periods last the followed plan's tau); the
// driver sleeps until then, publishes, and waits for the answer for one
// period of the last plan's tau (the configured tau before the first); no DDS
// call waits past the period (the crowd's and a goal's acknowledgment wait
// at most ack_share tau, and not at all while the planner is lost: a killed
// server stays matched for its lease duration, 20 s by default, and never
// acknowledges). A late answer is replaced by the last plan received,
// followed by LastPlan (its stopping continuation from the first period
// without an answer, then standing): Stale. No plan for silence_timeout:
// the reply says the planner is lost (the robot goes on to rest and stays);
// a plan answering a state again (a restarted server's too: its seq
// restarts, its state_seq answers our states) is followed at once. Only the
// first plan may be Silent (none within plan_timeout of the start).
// A plan is taken as an answer only when its state_seq and stamp are those
// of a state this driver sent (the last kSentStates), not older than the last
// plan received.
#pragma once

#include "safewalk/client/node.hpp"
#include "safewalk/sim/driver.hpp"

#include <atomic>
#include <chrono>
#include <deque>
#include <utility>
#include <memory>
#include <optional>
#include <string>

namespace safewalk::sim {

struct DdsDriverOptions {
  int domain_id = 0;
  std::string robot_id = "robot";
  std::string qos_file;            ///< "" = client::resolve_qos_file() rules
  std::string security_dir;        ///< DDS Security role folder (docs/security.md); "" = none
  double discovery_timeout = 10.0; ///< s to find the planner
  double plan_timeout = 5.0;       ///< s without an answer before "planner silent" (lockstep; realtime: the first plan)
  bool realtime = false;
  double tau = 0.1;                ///< s, the realtime period until the first plan gives its tau
  double silence_timeout = 0.3;    ///< s without any plan before "planner lost" (realtime)
};

class DdsDriver final : public PlanDriver {
 public:
  /// Creates the DDS entities (throws client::DdsError) and waits for the
  /// planner: throws std::runtime_error("no planner found on domain N within
  /// T s") when no server reader/writer matches in time.
  DdsDriver(const DdsDriverOptions& options, const std::atomic<bool>& stop);
  ~DdsDriver() override;

  void send_goal(const planner::WalkGoal& goal) override;
  void send_crowd(const planner::CrowdObservation& crowd) override;
  PlanReply request_plan(const planner::RobotState& state) override;
  std::string name() const override { return options_.realtime ? "dds_realtime" : "dds_lockstep"; }

 private:
  using Clock = std::chrono::steady_clock;
  // Takes plans until one answers state (seq, stamp) or `deadline`; true when answered.
  bool receive_until(std::uint64_t seq, double stamp, Clock::time_point deadline);
  // Whether `plan` answers a state this driver sent (seq and stamp), not older than the last plan.
  bool answers_our_state(const safewalk::WalkPlan& plan, std::uint64_t seq) const;
  // Waits for the acknowledgment of `writer` up to `timeout`, within the
  // period in realtime (none while the planner is lost).
  template <class W>
  void wait_acknowledged(const W& writer, Clock::time_point realtime_limit) const;
  bool planner_lost() const;
  /// The current period's expected length: the last plan's tau, the configured one before any.
  double period_tau() const;

  /// States remembered to recognize the plans answering them.
  static constexpr std::size_t kSentStates = 64;

  DdsDriverOptions options_;
  const std::atomic<bool>& stop_;
  std::unique_ptr<client::Node> node_;
  std::unique_ptr<client::Writer<safewalk::WalkGoal>> goals_;
  std::unique_ptr<client::Writer<safewalk::CrowdObservation>> crowds_;
  std::unique_ptr<client::Writer<safewalk::RobotState>> states_;
  std::unique_ptr<client::Reader<safewalk::WalkPlan>> plans_;
  std::optional<planner::CrowdObservation> pending_crowd_;
  LastPlan last_;  ///< the newest plan received and its continuation
  std::deque<std::pair<std::uint64_t, double>> sent_;  ///< (seq, stamp) of the last states sent
  Clock::time_point start_;
  Clock::time_point last_plan_time_;
};

}  // namespace safewalk::sim
