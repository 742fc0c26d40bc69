// The real safewalk-server, as a separate process on a private domain:
// one plan per state (state_seq matching, in order), bad input answered with
// PLAN_INVALID_INPUT naming the field while the service keeps running,
// clean exit on SIGTERM/SIGINT, one clear line for a bad start.
//
// Inputs are published with safewalk::client; plans are read with a plain
// Fast DDS subscriber (generated types only), so that the server is checked
// against the IDL, not against the client library.
#include "dds_test_support.hpp"

#include "safewalk/client/node.hpp"

#include "safewalk/version.hpp"

#include <nlohmann/json.hpp>
#include "safewalkPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;
namespace client = safewalk::client;
using safewalk::test::ChildProcess;

namespace {

constexpr const char* kRobot = "robot";
constexpr auto kReaderSideMatch = std::chrono::milliseconds(300);  // as safewalk-sim's settle after matching

// Plain Fast DDS subscriber of safewalk/plan: reliable, transient local,
// KEEP_ALL, so that it would see a duplicate or a stray plan.
class RawPlanSubscriber : public fdds::DataReaderListener {
 public:
  explicit RawPlanSubscriber(int domain) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
    if (participant_ == nullptr) throw std::runtime_error("raw participant");
    fdds::TypeSupport type(new safewalk::WalkPlanPubSubType());
    type.register_type(participant_);
    topic_ = participant_->create_topic("safewalk/plan", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
    qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    reader_ = subscriber_->create_datareader(topic_, qos, this);
    if (topic_ == nullptr || subscriber_ == nullptr || reader_ == nullptr) throw std::runtime_error("raw reader");
  }
  ~RawPlanSubscriber() override {
    reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  void on_data_available(fdds::DataReader* reader) override {
    safewalk::WalkPlan plan;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&plan, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      plans_.push_back(plan);
      changed_.notify_all();
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    std::lock_guard<std::mutex> lock(mutex_);
    matched_ = s.current_count;
    changed_.notify_all();
  }

  bool wait_for_match(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return matched_ > 0; });
  }
  std::optional<safewalk::WalkPlan> next(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!changed_.wait_for(lock, timeout, [&] { return !plans_.empty(); })) return std::nullopt;
    auto plan = plans_.front();
    plans_.pop_front();
    return plan;
  }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Topic* topic_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<safewalk::WalkPlan> plans_;
  int matched_ = 0;
};

// A running server on a private domain with its inputs and a raw plan reader.
class dds_server : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = safewalk::test::private_domain_id();
    std::vector<std::string> args{"--domain", std::to_string(domain_), "--robot-id", kRobot};
    args.insert(args.end(), extra_args_.begin(), extra_args_.end());
    server_ = std::make_unique<ChildProcess>(SAFEWALK_SERVER_BIN, args);
    node_ = std::make_unique<client::Node>(domain_);
    states_ = std::make_unique<client::Writer<safewalk::RobotState>>(*node_);
    goals_ = std::make_unique<client::Writer<safewalk::WalkGoal>>(*node_);
    crowds_ = std::make_unique<client::Writer<safewalk::CrowdObservation>>(*node_);
    plans_ = std::make_unique<RawPlanSubscriber>(domain_);
    ASSERT_TRUE(states_->wait_for_match(10s)) << "server did not start: " << server_->stderr_text();
    ASSERT_TRUE(goals_->wait_for_match(10s));
    ASSERT_TRUE(crowds_->wait_for_match(10s));
    ASSERT_TRUE(plans_->wait_for_match(10s));
    // A writer's match is seen before the remote reader has matched the
    // writer in turn; a volatile sample written in between is dropped by
    // that reader. Give the server's readers the moment safewalk-sim gives them.
    std::this_thread::sleep_for(kReaderSideMatch);
  }
  void TearDown() override {
    if (server_ && server_->running()) {
      server_->signal(SIGTERM);
      const auto status = server_->wait_exit(5s);
      ASSERT_TRUE(status.has_value()) << "server ignored SIGTERM";
      EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << "status " << *status;
    }
    // Bad input is answered on the wire (and reported on stderr), never crashed on.
    if (server_) expect_only_reports(server_->stderr_text());
  }

  // The server's stderr holds its banner, refusal and statistics lines only.
  static void expect_only_reports(const std::string& err) {
    std::istringstream lines(err);
    std::string line;
    int n = 0;
    while (std::getline(lines, line)) {
      if (n++ == 0) {
        EXPECT_EQ(line.rfind(std::string("safewalk-server ") + safewalk::kVersion + ": domain ", 0), 0u) << line;
        continue;
      }
      // (a test that pauses longer than --robot-timeout ends the robot's session)
      EXPECT_TRUE(line.rfind("safewalk-server: refused ", 0) == 0 || line.rfind("safewalk-server: stats at ", 0) == 0 ||
                  line.rfind("safewalk-server: robot '", 0) == 0)
          << "unexpected server output: " << line;
    }
    EXPECT_GE(n, 1) << "no banner";
  }

  // Writes and waits until the server has it (reliable: acknowledged).
  void send_goal(const safewalk::WalkGoal& g) {
    goals_->write(g);
    ASSERT_TRUE(goals_->wait_for_acknowledgments(5s));
  }
  void send_crowd(const safewalk::CrowdObservation& c) {
    crowds_->write(c);
    ASSERT_TRUE(crowds_->wait_for_acknowledgments(20s));
  }
  // Lockstep: one state, its plan.
  safewalk::WalkPlan plan_for(const safewalk::RobotState& s) {
    states_->write(s);
    auto plan = plans_->next(10s);
    if (!plan) {
      ADD_FAILURE() << "no plan for state " << s.seq() << "; server running: " << server_->running();
      return safewalk::WalkPlan();
    }
    EXPECT_EQ(plan->state_seq(), s.seq());
    EXPECT_GT(plan->seq(), last_plan_seq_) << "plan.seq must increase";
    last_plan_seq_ = plan->seq();
    return *plan;
  }
  safewalk::RobotState next_state() { return safewalk::test::standing_state(kRobot, ++state_seq_); }

  // A valid state after bad input plans normally.
  void expect_plans_normally() {
    const auto plan = plan_for(next_state());
    EXPECT_NE(plan.status(), safewalk::PLAN_INVALID_INPUT) << plan.message();
    EXPECT_NE(plan.status(), safewalk::PLAN_SOLVER_FAILURE) << plan.message();
    EXPECT_FALSE(plan.samples().empty());
    EXPECT_TRUE(server_->running());
  }

  void expect_invalid(const safewalk::WalkPlan& plan, const std::string& field) {
    EXPECT_EQ(plan.status(), safewalk::PLAN_INVALID_INPUT) << plan.message();
    EXPECT_NE(plan.message().find(field), std::string::npos)
        << "message '" << plan.message() << "' does not name " << field;
  }

  std::vector<std::string> extra_args_;  // set by a derived fixture's constructor
  int domain_ = 0;
  std::uint64_t state_seq_ = 0;
  std::uint64_t last_plan_seq_ = 0;
  std::unique_ptr<ChildProcess> server_;
  std::unique_ptr<client::Node> node_;
  std::unique_ptr<client::Writer<safewalk::RobotState>> states_;
  std::unique_ptr<client::Writer<safewalk::WalkGoal>> goals_;
  std::unique_ptr<client::Writer<safewalk::CrowdObservation>> crowds_;
  std::unique_ptr<RawPlanSubscriber> plans_;
};

}  // namespace

// (b) One plan per state, answering it: state_seq, stamp, robot id, wire
// version, samples[0] = the state, footsteps[0] = the support foot.
TEST_F(dds_server, AnswersEveryStateWithExactlyOnePlan) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  for (int k = 0; k < 20; ++k) {
    const auto state = next_state();
    const auto plan = plan_for(state);
    EXPECT_EQ(plan.robot_id(), kRobot);
    EXPECT_EQ(plan.wire_version(), safewalk::WIRE_VERSION);
    EXPECT_DOUBLE_EQ(plan.stamp(), state.stamp());
    EXPECT_NE(plan.status(), safewalk::PLAN_INVALID_INPUT) << plan.message();
    EXPECT_NE(plan.status(), safewalk::PLAN_NO_GOAL);
    ASSERT_FALSE(plan.samples().empty()) << plan.message();
    EXPECT_NEAR(plan.samples()[0].com().x(), state.com().x(), 1e-9);
    EXPECT_NEAR(plan.samples()[0].com().y(), state.com().y(), 1e-9);
    EXPECT_NEAR(plan.tau(), 0.1, 1e-12);
    ASSERT_FALSE(plan.footsteps().empty());
    EXPECT_NEAR(plan.footsteps()[0].position().x(), state.support().position().x(), 1e-9);
    EXPECT_EQ(plan.footsteps()[0].side(), state.support().side());
    EXPECT_GE(plan.stats().solve_ms(), 0.0);
  }
  EXPECT_FALSE(plans_->next(300ms).has_value()) << "a state was answered twice";
}

// (b) Without a goal the robot stands: PLAN_NO_GOAL (transient-local goal
// arriving later is then used).
TEST_F(dds_server, NoGoalYetThenGoal) {
  const auto plan = plan_for(next_state());
  EXPECT_EQ(plan.status(), safewalk::PLAN_NO_GOAL) << plan.message();
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  expect_plans_normally();
}

// Messages of another robot id are ignored: no plan, no effect.
TEST_F(dds_server, IgnoresOtherRobots) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  send_goal(safewalk::test::velocity_goal("other", 1, 100.0));  // impossible, but not ours
  send_crowd(safewalk::test::crowd_of("other", 1, 3, -1.0));    // invalid, but not ours
  states_->write(safewalk::test::standing_state("other", 999));
  ASSERT_TRUE(states_->wait_for_acknowledgments(5s));
  expect_plans_normally();
  EXPECT_FALSE(plans_->next(300ms).has_value()) << "a plan answered another robot";
}

// safewalk-listen, started after the plan was published (transient local),
// prints that plan as one JSON line with every field.
TEST_F(dds_server, ListenPrintsTheLastPlanAsJson) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  const auto plan = plan_for(next_state());
  ChildProcess listen(SAFEWALK_LISTEN_BIN, {"--domain", std::to_string(domain_), "--robot-id", kRobot, "--count",
                                           "1", "--timeout", "10"});
  const auto status = listen.wait_exit(15s);
  ASSERT_TRUE(status.has_value());
  ASSERT_TRUE(WIFEXITED(*status));
  ASSERT_EQ(WEXITSTATUS(*status), 0) << listen.stderr_text();
  const std::string out = listen.stdout_text();
  ASSERT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.size(), 22u);
  EXPECT_EQ(j["robot_id"], kRobot);
  EXPECT_EQ(j["sqp"]["method"], plan.sqp().method());  // what the server's planner said
  EXPECT_EQ(j["sqp"]["newton_iterations"], plan.sqp().newton_iterations());
  EXPECT_EQ(j["seq"], plan.seq());
  EXPECT_EQ(j["state_seq"], plan.state_seq());
  EXPECT_EQ(j["strategy"], plan.strategy());
  ASSERT_EQ(j["samples"].size(), plan.samples().size());
  EXPECT_DOUBLE_EQ(j["samples"].back()["com"]["x"].get<double>(), plan.samples().back().com().x());
  EXPECT_EQ(j["footsteps"].size(), plan.footsteps().size());
  EXPECT_DOUBLE_EQ(j["stats"]["solve_ms"].get<double>(), plan.stats().solve_ms());
}

// (c) Bad input over DDS.
TEST_F(dds_server, NanStateIsInvalidInputThenRecovers) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  expect_plans_normally();
  auto state = next_state();
  state.com().x(std::numeric_limits<double>::quiet_NaN());
  const auto plan = plan_for(state);
  expect_invalid(plan, "com");
  EXPECT_TRUE(plan.samples().empty());
  expect_plans_normally();
}

TEST_F(dds_server, OutOfRangeSideIsInvalidInputThenRecovers) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  auto state = next_state();
  state.support().side(static_cast<safewalk::Side>(7));
  expect_invalid(plan_for(state), "support.side");
  expect_plans_normally();
}

TEST_F(dds_server, NegativeRadiusIsInvalidInputThenRecovers) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  send_crowd(safewalk::test::crowd_of(kRobot, 1, 3));
  expect_plans_normally();
  auto crowd = safewalk::test::crowd_of(kRobot, 2, 3);
  crowd.people()[1].radius(-0.5);
  send_crowd(crowd);
  expect_invalid(plan_for(next_state()), "radius");
  expect_plans_normally();
}

TEST_F(dds_server, OversizedCrowdIsInvalidInputThenRecovers) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  send_crowd(safewalk::test::crowd_of(kRobot, 1, 100000));  // 4.8 MB, far above max_people
  expect_invalid(plan_for(next_state()), "people");
  expect_plans_normally();
}

TEST_F(dds_server, ImpossibleGoalIsInvalidInputThenRecovers) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  expect_plans_normally();
  safewalk::WalkGoal goal;
  goal.robot_id(kRobot);
  goal.seq(2);
  goal.mode(safewalk::GOAL_POSITION);
  goal.position().x(2.0);
  goal.max_speed(100.0);  // above goal.max_speed_limit
  send_goal(goal);
  expect_invalid(plan_for(next_state()), "max_speed");
  expect_plans_normally();
}

// An absurdly long robot id (not ours) neither crashes nor answers.
TEST_F(dds_server, AbsurdRobotIdIsIgnored) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  states_->write(safewalk::test::standing_state(std::string(1 << 20, 'x'), 1));
  ASSERT_TRUE(states_->wait_for_acknowledgments(10s));
  expect_plans_normally();
}

// (d) SIGTERM / SIGINT: prompt exit with status 0.
TEST_F(dds_server, ExitsZeroOnSigterm) {
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  expect_plans_normally();
  const auto t0 = std::chrono::steady_clock::now();
  server_->signal(SIGTERM);
  const auto status = server_->wait_exit(3s);
  ASSERT_TRUE(status.has_value()) << "server still running 3 s after SIGTERM";
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0) << server_->stderr_text();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  expect_only_reports(server_->stderr_text());
}

TEST_F(dds_server, ExitsZeroOnSigint) {
  server_->signal(SIGINT);
  const auto status = server_->wait_exit(3s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0) << server_->stderr_text();
}

// What the server says: a banner, a line per refused input, statistics on
// stderr and on safewalk/diagnostics; every plan reports the latest goal's fate.
class dds_server_reports : public dds_server {
 protected:
  dds_server_reports() { extra_args_ = {"--stats-period", "0.3"}; }
};

TEST_F(dds_server_reports, BannerRefusalsGoalFateAndStatistics) {
  client::Reader<safewalk::ServerDiagnostics> diagnostics(*node_);
  ASSERT_TRUE(diagnostics.wait_for_match(10s));
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  auto plan = plan_for(next_state());
  EXPECT_EQ(plan.goal_seq(), 1u);
  EXPECT_EQ(plan.goal_fate(), safewalk::GOAL_ACCEPTED);
  safewalk::WalkGoal too_fast = safewalk::test::velocity_goal(kRobot, 2, 0.3);
  too_fast.mode(safewalk::GOAL_POSITION);
  too_fast.max_speed(100.0);
  send_goal(too_fast);
  plan = plan_for(next_state());
  expect_invalid(plan, "max_speed");
  // Reported until the next goal, by plans that plan normally again.
  for (int k = 0; k < 2; ++k) {
    plan = plan_for(next_state());
    EXPECT_EQ(plan.status(), safewalk::PLAN_WALKING) << plan.message();
    EXPECT_EQ(plan.goal_seq(), 2u);
    EXPECT_EQ(plan.goal_fate(), safewalk::GOAL_REFUSED);
    EXPECT_NE(plan.goal_message().find("max_speed"), std::string::npos) << plan.goal_message();
  }
  auto nan = next_state();
  nan.com_velocity().y(std::numeric_limits<double>::quiet_NaN());
  expect_invalid(plan_for(nan), "com_velocity");
  expect_plans_normally();
  const std::uint64_t states = state_seq_;

  // The diagnostics catch up with everything above within a few periods.
  std::optional<safewalk::ServerDiagnostics> d;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    d = diagnostics.wait_for_sample(1s);
    if (d && d->states() == states) break;
  }
  ASSERT_TRUE(d.has_value()) << "no diagnostics";
  EXPECT_EQ(d->robot_id(), kRobot);
  EXPECT_EQ(d->version(), safewalk::kVersion);
  EXPECT_EQ(d->wire_version(), safewalk::WIRE_VERSION);
  EXPECT_EQ(d->strategy(), "mitigation");
  EXPECT_EQ(d->states(), states);
  EXPECT_EQ(d->plans(), states);
  EXPECT_EQ(d->states_refused(), 1u);
  EXPECT_EQ(d->goals(), 2u);
  EXPECT_EQ(d->goals_refused(), 1u);
  EXPECT_EQ(d->crowds_refused(), 0u);
  EXPECT_EQ(d->solver_failures(), 0u);
  EXPECT_GT(d->uptime(), 0.0);

  const std::string err = server_->stderr_text();
  EXPECT_NE(err.find("', wire version 3, no DDS Security, statistics every 0.3 s, robot timeout 2 s\n"), std::string::npos) << err;
  EXPECT_NE(err.find("robot '" + std::string(kRobot) + "', strategy mitigation, map none"), std::string::npos) << err;
  EXPECT_NE(err.find("safewalk-server: refused goal seq 2: "), std::string::npos) << err;
  EXPECT_NE(err.find("safewalk-server: refused state seq " + std::to_string(nan.seq()) + ": state.com_velocity.y"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("safewalk-server: stats at "), std::string::npos) << err;
  EXPECT_NE(err.find("refused 1 states, 1 goals, 0 crowds"), std::string::npos) << err;
  EXPECT_NE(err.find("skipped 0 inputs, 0 states; second writer 0 samples; sessions 1;"), std::string::npos) << err;
}

// (b) A burst of states: the server answers the newest state waiting, not a
// backlog. Every plan answers a state of the burst, in order, the last state
// is answered, and every state is either planned or counted as skipped
// (ServerDiagnostics: states + states_skipped = states written).
TEST_F(dds_server_reports, AnswersTheNewestStateOfABurst) {
  client::Reader<safewalk::ServerDiagnostics> diagnostics(*node_);
  ASSERT_TRUE(diagnostics.wait_for_match(10s));
  send_goal(safewalk::test::velocity_goal(kRobot, 1, 0.3));
  const auto first = plan_for(next_state());  // lockstep: plan.seq == 1
  EXPECT_EQ(first.seq(), 1u);
  constexpr int kBurst = 8;  // the robot_state depth of config/qos.xml: DDS keeps them all
  for (int k = 0; k < kBurst; ++k) states_->write(next_state());
  std::uint64_t last_state_seq = first.state_seq();
  std::uint64_t last_seq = first.seq();
  while (last_state_seq < state_seq_) {
    auto plan = plans_->next(10s);
    ASSERT_TRUE(plan.has_value()) << "no plan after state_seq " << last_state_seq;
    EXPECT_GT(plan->state_seq(), last_state_seq) << "plans out of order or twice";
    EXPECT_GT(plan->seq(), last_seq);
    last_state_seq = plan->state_seq();
    last_seq = plan->seq();
  }
  EXPECT_EQ(last_state_seq, state_seq_) << "the newest state was not answered";
  EXPECT_LE(last_seq, 1u + kBurst);
  EXPECT_FALSE(plans_->next(300ms).has_value());
  std::optional<safewalk::ServerDiagnostics> d;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    d = diagnostics.wait_for_sample(1s);
    if (d && d->plans() == last_seq) break;
  }
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->plans(), last_seq);
  EXPECT_EQ(d->states(), last_seq);
  EXPECT_EQ(d->states() + d->states_skipped(), 1u + kBurst) << "a state was neither planned nor counted";
  EXPECT_EQ(d->sessions(), 1u);
  std::printf("burst of %d states: %llu planned, %llu skipped\n", kBurst,
              static_cast<unsigned long long>(d->states() - 1), static_cast<unsigned long long>(d->states_skipped()));
}

// Bad start: one clear line on stderr, non-zero exit, before any DDS.
namespace {
void expect_refused(const std::vector<std::string>& args, const std::string& named) {
  ChildProcess server(SAFEWALK_SERVER_BIN, args);
  const auto status = server.wait_exit(10s);
  ASSERT_TRUE(status.has_value()) << "server started anyway";
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_NE(WEXITSTATUS(*status), 0);
  const std::string err = server.stderr_text();
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(err.rfind("safewalk-server: ", 0), 0u) << err;
  EXPECT_NE(err.find(named), std::string::npos) << err;
}
}  // namespace

TEST(dds_server_start, UnknownStrategyIsRefused) {
  expect_refused({"--domain", std::to_string(safewalk::test::private_domain_id()), "--strategy", "bogus_strategy"},
                 "bogus_strategy");
}

TEST(dds_server_start, MissingConfigIsRefused) {
  expect_refused({"--domain", std::to_string(safewalk::test::private_domain_id()), "--config",
                  "/nonexistent/server.yaml"},
                 "/nonexistent/server.yaml");
}

TEST(dds_server_start, MissingMapIsRefused) {
  expect_refused({"--domain", std::to_string(safewalk::test::private_domain_id()), "--map", "/nonexistent/map.bt"},
                 "/nonexistent/map.bt");
}

TEST(dds_server_start, BadDomainIsRefused) {
  expect_refused({"--domain", "999"}, "999");
}

TEST(dds_server_start, CorruptMapIsRefused) {
  const std::string not_a_map = std::string(SAFEWALK_SOURCE_DIR) + "/config/qos.xml";
  expect_refused({"--domain", std::to_string(safewalk::test::private_domain_id()), "--map", not_a_map}, not_a_map);
}
