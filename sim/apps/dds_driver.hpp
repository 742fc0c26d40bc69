// safewalk-sim's driver: the planning service over DDS (safewalk::client).
//
// At start, plans already published (TRANSIENT_LOCAL: an earlier run's
// last plan) are dropped; a plan answers state k when its state_seq is k and
// its stamp the state's; plans for states not sent yet are ignored.
// Lockstep (default): each request publishes the buffered crowd observation,
// waits until the server acknowledged it, publishes the state and waits for
// the plan with that state_seq (older plans are dropped) up to plan_timeout.
// Realtime: period k starts at wall time T0 + k tau; the driver sleeps until
// then, publishes, and waits for the answer until T0 + (k + 1) tau; a late
// answer is replaced by the last plan received, followed at its sample
// k - state_seq (Stale), until no plan has come for plan_timeout (Silent).
#pragma once

#include "safewalk/client/node.hpp"
#include "safewalk/sim/driver.hpp"

#include <atomic>
#include <chrono>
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
  double plan_timeout = 5.0;       ///< s without an answer before "planner silent"
  bool realtime = false;
  double tau = 0.1;                ///< s, realtime period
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
  // Takes plans until one answers state (seq, stamp) or `deadline`; true when answered.
  bool receive_until(std::uint64_t seq, double stamp, std::chrono::steady_clock::time_point deadline);

  DdsDriverOptions options_;
  const std::atomic<bool>& stop_;
  std::unique_ptr<client::Node> node_;
  std::unique_ptr<client::Writer<safewalk::WalkGoal>> goals_;
  std::unique_ptr<client::Writer<safewalk::CrowdObservation>> crowds_;
  std::unique_ptr<client::Writer<safewalk::RobotState>> states_;
  std::unique_ptr<client::Reader<safewalk::WalkPlan>> plans_;
  std::optional<planner::CrowdObservation> pending_crowd_;
  std::optional<planner::Plan> last_;  ///< the newest plan received
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_plan_time_;
};

}  // namespace safewalk::sim
