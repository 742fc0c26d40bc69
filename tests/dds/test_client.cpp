// safewalk::client over DDS loopback: every topic type survives a round trip
// with the project QoS, transient-local late joiners get the last sample,
// oversized samples neither abort nor get lost, and the conversions and the
// JSON encoding keep every field.
#include "dds_test_support.hpp"

#include "safewalk/client/convert.hpp"
#include "safewalk/client/json.hpp"
#include "safewalk/client/node.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <csignal>
#include <fstream>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>

using namespace std::chrono_literals;
namespace client = safewalk::client;
using safewalk::test::private_domain_id;

// The domain allocator: two claims of one process differ, a claimed domain's
// lock cannot be taken by anybody else while we live, and the same index
// gives the same domain again. Every RTPS port of a claimed domain (up to
// participant 20) lies below the kernel's ephemeral range, so no outgoing
// socket of another process can hold its discovery port.
TEST(PrivateDomain, ClaimsAreDistinctHeldAndStable) {
  int ephemeral_low = 32768;
  if (std::ifstream range("/proc/sys/net/ipv4/ip_local_port_range"); range) range >> ephemeral_low;
  const int a = private_domain_id(0);
  const int b = private_domain_id(1);
  EXPECT_NE(a, b);
  EXPECT_EQ(private_domain_id(0), a);
  for (const int id : {a, b}) {
    EXPECT_GE(id, 1);
    EXPECT_LT(7400 + 250 * id + 11 + 2 * 20, ephemeral_low) << "domain " << id;
    const std::string path = "/tmp/safewalk-dds-domain-" + std::to_string(id) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    ASSERT_GE(fd, 0) << path;
    EXPECT_NE(::flock(fd, LOCK_EX | LOCK_NB), 0) << "domain " << id << " is not held";
    ::close(fd);
  }
}

// A process the test started keeps the test's domain claimed after the test
// died: a "test" claims a domain, starts a long-lived "server" and exits; the
// domain stays held while the server lives and is free once it is gone.
TEST(PrivateDomain, AProcessLeftRunningKeepsTheDomainClaimed) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t test = ::fork();
  ASSERT_GE(test, 0);
  if (test == 0) {
    ::close(fds[0]);
    const int id = private_domain_id(97);  // an index no other test of this process claims
    int exec_fds[2];  // closed by the server's exec: EOF says the server runs "sleep"
    if (::pipe2(exec_fds, O_CLOEXEC) != 0) ::_exit(1);
    const pid_t server = ::fork();
    if (server == 0) {
      ::close(exec_fds[0]);
      ::execlp("sleep", "sleep", "30", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(exec_fds[1]);
    char byte = 0;
    while (::read(exec_fds[0], &byte, 1) > 0) {
    }
    const long message[2] = {id, static_cast<long>(server)};
    const ssize_t written = ::write(fds[1], message, sizeof message);
    ::_exit(written == static_cast<ssize_t>(sizeof message) ? 0 : 1);
  }
  ::close(fds[1]);
  long message[2] = {0, 0};
  ASSERT_EQ(::read(fds[0], message, sizeof message), static_cast<ssize_t>(sizeof message));
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(test, &status, 0), test);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string path = "/tmp/safewalk-dds-domain-" + std::to_string(message[0]) + ".lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  ASSERT_GE(fd, 0) << path;
  EXPECT_NE(::flock(fd, LOCK_EX | LOCK_NB), 0) << "domain " << message[0] << " was freed while its server lives";
  ::kill(static_cast<pid_t>(message[1]), SIGKILL);
  bool freed = false;
  for (int i = 0; i < 500 && !freed; ++i) {  // the kernel drops the lock as the server's files close
    freed = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    if (!freed) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(freed) << "domain " << message[0] << " still held after its server died";
  ::close(fd);
}

namespace {

// Publishes `sample` from one participant and receives it on another.
template <class T>
T round_trip(const T& sample) {
  const int domain = private_domain_id();
  client::Node pub_node(domain);
  client::Node sub_node(domain);
  client::Writer<T> writer(pub_node);
  client::Reader<T> reader(sub_node);
  EXPECT_TRUE(writer.wait_for_match(5s));
  EXPECT_TRUE(reader.wait_for_match(5s));
  writer.write(sample);
  auto received = reader.wait_for_sample(10s);
  EXPECT_TRUE(received.has_value()) << client::TopicTraits<T>::topic;
  return received.value_or(T());
}

}  // namespace

TEST(dds_client, RobotStateRoundTrip) {
  safewalk::RobotState s = safewalk::test::standing_state("robot", 42);
  s.com_velocity().x(0.3);
  s.com_acceleration().y(-0.2);
  s.support().side(safewalk::SIDE_RIGHT);
  s.support().theta(0.3);
  s.step_elapsed(0.4);
  const auto r = round_trip(s);
  EXPECT_EQ(r, s);
  EXPECT_EQ(r.seq(), 42u);
  EXPECT_EQ(r.support().side(), safewalk::SIDE_RIGHT);
  EXPECT_DOUBLE_EQ(r.step_elapsed(), 0.4);
}

TEST(dds_client, WalkGoalRoundTrip) {
  safewalk::WalkGoal g;
  g.robot_id("robot");
  g.seq(3);
  g.mode(safewalk::GOAL_POSITION);
  g.position().x(4.0);
  g.position().y(-1.5);
  g.max_speed(0.4);
  const auto r = round_trip(g);
  EXPECT_EQ(r, g);
  EXPECT_EQ(r.mode(), safewalk::GOAL_POSITION);
  EXPECT_DOUBLE_EQ(r.position().y(), -1.5);
}

TEST(dds_client, CrowdRoundTrip) {
  const auto c = safewalk::test::crowd_of("robot", 9, 12);
  const auto r = round_trip(c);
  EXPECT_EQ(r, c);
  ASSERT_EQ(r.people().size(), 12u);
  EXPECT_DOUBLE_EQ(r.people()[11].position().x(), 20.0 + 1.5 * 11);
}

TEST(dds_client, WalkPlanRoundTrip) {
  const auto p = safewalk::test::sample_plan(5);
  const auto r = round_trip(p);
  EXPECT_EQ(r, p);
  EXPECT_EQ(r.samples().size(), 19u);
  EXPECT_EQ(r.footsteps().size(), 3u);
  EXPECT_EQ(r.message(), "a person approaches from the left");
}

// fastddsgen sizes unbounded sequences for 100 elements; 100000 people
// (4.8 MB, fragmented) must still arrive whole.
TEST(dds_client, OversizedCrowdArrivesWhole) {
  const auto c = safewalk::test::crowd_of("robot", 1, 100000);
  const auto r = round_trip(c);
  ASSERT_EQ(r.people().size(), 100000u);
  EXPECT_EQ(r, c);
}

// fastddsgen 2.3.0 serializes the key into a 260-byte buffer; a longer
// robot_id threw out of write() before the safe type support.
TEST(dds_client, LongRobotIdDoesNotThrow) {
  safewalk::RobotState s = safewalk::test::standing_state(std::string(100000, 'r'), 1);
  const auto r = round_trip(s);
  EXPECT_EQ(r.robot_id().size(), 100000u);
  EXPECT_EQ(r, s);
}

// Two robot ids are two instances: keep last 1 is per instance.
TEST(dds_client, GoalsOfTwoRobotsAreTwoInstances) {
  const int domain = private_domain_id();
  client::Node pub_node(domain);
  client::Writer<safewalk::WalkGoal> writer(pub_node);
  writer.write(safewalk::test::velocity_goal("alice", 1, 0.1));
  writer.write(safewalk::test::velocity_goal("bob", 1, 0.2));
  writer.write(safewalk::test::velocity_goal("alice", 2, 0.3));
  client::Node sub_node(domain);
  client::Reader<safewalk::WalkGoal> reader(sub_node);  // late joiner
  std::map<std::string, std::uint64_t> last_seq;
  for (int i = 0; i < 2; ++i) {
    auto g = reader.wait_for_sample(10s);
    ASSERT_TRUE(g.has_value());
    last_seq[g->robot_id()] = g->seq();
  }
  EXPECT_EQ(last_seq["alice"], 2u);
  EXPECT_EQ(last_seq["bob"], 1u);
  EXPECT_FALSE(reader.wait_for_sample(300ms).has_value());
}

// safewalk/plan is transient local, keep last 1: a late joiner gets exactly
// the last plan.
TEST(dds_client, LateJoinerGetsTheLastPlan) {
  const int domain = private_domain_id();
  client::Node pub_node(domain);
  client::Writer<safewalk::WalkPlan> writer(pub_node);
  for (std::uint64_t seq = 1; seq <= 3; ++seq) writer.write(safewalk::test::sample_plan(seq));
  client::Node sub_node(domain);
  client::Reader<safewalk::WalkPlan> reader(sub_node);
  auto p = reader.wait_for_sample(10s);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(*p, safewalk::test::sample_plan(3));
  EXPECT_FALSE(reader.wait_for_sample(300ms).has_value()) << "only the last plan is kept";
}

// robot_state is volatile: a late joiner gets nothing old.
TEST(dds_client, LateJoinerGetsNoOldState) {
  const int domain = private_domain_id();
  client::Node pub_node(domain);
  client::Writer<safewalk::RobotState> writer(pub_node);
  writer.write(safewalk::test::standing_state("robot", 1));
  client::Node sub_node(domain);
  client::Reader<safewalk::RobotState> reader(sub_node);
  ASSERT_TRUE(reader.wait_for_match(5s));
  EXPECT_FALSE(reader.wait_for_sample(300ms).has_value());
  writer.write(safewalk::test::standing_state("robot", 2));
  auto s = reader.wait_for_sample(10s);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->seq(), 2u);
}

TEST(dds_client, CallbackReceivesEverySampleInOrder) {
  const int domain = private_domain_id();
  client::Node node(domain);
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::uint64_t> seqs;
  client::Reader<safewalk::RobotState> reader(node, [&](safewalk::RobotState&& s) {
    std::lock_guard<std::mutex> lock(mutex);
    seqs.push_back(s.seq());
    cv.notify_all();
  });
  client::Writer<safewalk::RobotState> writer(node);
  ASSERT_TRUE(writer.wait_for_match(5s));
  for (std::uint64_t seq = 1; seq <= 8; ++seq) writer.write(safewalk::test::standing_state("robot", seq));
  std::unique_lock<std::mutex> lock(mutex);
  ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return seqs.size() >= 8; }));
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6, 7, 8}));
}

TEST(dds_client, QosFileResolution) {
  EXPECT_THROW(client::resolve_qos_file("/nonexistent/qos.xml"), client::DdsError);
  const std::string shipped = std::string(SAFEWALK_SOURCE_DIR) + "/config/qos.xml";
  EXPECT_EQ(client::resolve_qos_file(shipped), shipped);
  setenv("SAFEWALK_QOS_FILE", "/nonexistent/env-qos.xml", 1);
  try {
    client::resolve_qos_file();
    ADD_FAILURE() << "a missing $SAFEWALK_QOS_FILE must be refused";
  } catch (const client::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("SAFEWALK_QOS_FILE"), std::string::npos) << e.what();
  }
  EXPECT_THROW(client::Node{private_domain_id()}, client::DdsError);
  unsetenv("SAFEWALK_QOS_FILE");
  EXPECT_EQ(client::resolve_qos_file(), client::default_qos_file());
  EXPECT_THROW(client::Node(233), client::DdsError);
}

// The shipped participant talks UDPv4 only: Fast DDS 2.9's shared-memory
// transport loses the samples sent to a participant that was killed and
// started again on the same host (its port is reopened as a zombie and the
// segment the peers still write to is removed), which is the restart every
// robot must survive (docs/dds.md, "Transports").
TEST(dds_client, ShippedParticipantUsesUdpOnly) {
  client::Node node(private_domain_id());
  const auto& transport = node.participant()->get_qos().transport();
  EXPECT_FALSE(transport.use_builtin_transports) << "the builtin transports include shared memory";
  ASSERT_EQ(transport.user_transports.size(), 1u);
  EXPECT_NE(std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
                transport.user_transports.front()),
            nullptr)
      << "the one transport is UDPv4";
}

TEST(dds_client, PlanConversionKeepsEveryField) {
  const auto wire = safewalk::test::sample_plan(8);
  const safewalk::planner::Plan plan = client::from_wire(wire);
  EXPECT_EQ(plan.status, safewalk::planner::PlanStatus::CollisionMitigation);
  EXPECT_EQ(plan.state_seq, 108u);
  ASSERT_EQ(plan.samples.size(), 19u);
  EXPECT_DOUBLE_EQ(plan.samples[4].jerk.x(), 1.5 - 4);
  EXPECT_EQ(plan.footsteps[1].side, safewalk::planner::Side::Right);
  EXPECT_EQ(client::to_wire(plan, "robot", 8), wire);
  EXPECT_EQ(plan.sqp.method, "safe");
  EXPECT_EQ(plan.sqp.newton_iterations, 4u);
  EXPECT_EQ(plan.sqp.first_feasible_iteration, 2);
  EXPECT_TRUE(plan.sqp.relaxed);
  EXPECT_EQ(plan.sqp.factorizations, 17u);
  EXPECT_EQ(plan.sqp.factorization_lower_bound, 6u);
  EXPECT_EQ(plan.sqp.termination, "feasible");
  EXPECT_EQ(plan.sqp.qp_ms, 0.125);
  EXPECT_EQ(plan.sqp.total_ms, 0.375);
}

// Variable timing: each plan's own tau, rotated feet and their durations
// survive both conversions exactly.
TEST(dds_client, PlanConversionKeepsTauYawsAndDurations) {
  auto wire = safewalk::test::sample_plan(9);
  wire.tau(0.12);
  const double durations[] = {0.64, 0.96, 0.8};
  for (std::size_t i = 0; i < wire.footsteps().size(); ++i) {
    wire.footsteps()[i].theta(0.3 * static_cast<double>(i) - 0.25);
    wire.footsteps()[i].duration(durations[i]);
  }
  const safewalk::planner::Plan plan = client::from_wire(wire);
  EXPECT_EQ(plan.tau, 0.12);
  ASSERT_EQ(plan.footsteps.size(), 3u);
  for (std::size_t i = 0; i < plan.footsteps.size(); ++i) {
    EXPECT_EQ(plan.footsteps[i].theta, 0.3 * static_cast<double>(i) - 0.25);
    EXPECT_EQ(plan.footsteps[i].duration, durations[i]);
  }
  EXPECT_EQ(client::to_wire(plan, "robot", 9), wire);
}

TEST(dds_client, InputConversionsRoundTrip) {
  const auto state = safewalk::test::standing_state("r2", 4);
  EXPECT_EQ(client::to_wire(client::from_wire(state), "r2"), state);
  safewalk::WalkGoal goal = safewalk::test::velocity_goal("r2", 2, 0.4);
  goal.mode(safewalk::GOAL_STOP);
  EXPECT_EQ(client::to_wire(client::from_wire(goal), "r2"), goal);
  const auto crowd = safewalk::test::crowd_of("r2", 6, 5);
  EXPECT_EQ(client::to_wire(client::from_wire(crowd), "r2"), crowd);
}

TEST(dds_client, OutOfRangeEnumIsRefusedNamingTheField) {
  auto state = safewalk::test::standing_state("robot", 1);
  state.support().side(static_cast<safewalk::Side>(7));
  try {
    client::from_wire(state);
    ADD_FAILURE() << "side 7 accepted";
  } catch (const client::InvalidMessage& e) {
    EXPECT_NE(std::string(e.what()).find("support.side"), std::string::npos) << e.what();
  }
  auto goal = safewalk::test::velocity_goal("robot", 1, 0.1);
  goal.mode(static_cast<safewalk::GoalMode>(99));
  EXPECT_THROW(client::from_wire(goal), client::InvalidMessage);
}

TEST(dds_client, JsonHasEveryFieldOfThePlan) {
  auto wire = safewalk::test::sample_plan(2);
  wire.collision_velocity_person(std::nan(""));
  const nlohmann::json j = client::to_json(wire);
  for (const char* key : {"robot_id", "seq", "state_seq", "stamp", "status", "message", "collision_delay",
                          "collision_velocity_robot", "collision_velocity_person", "wire_version", "strategy",
                          "tau", "obstacle_clearance", "samples", "footsteps", "stats", "goal_seq", "goal_fate",
                          "goal_message", "stop_samples", "stop_footsteps", "sqp"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j.size(), 22u);
  EXPECT_EQ(j["sqp"].size(), 9u);
  EXPECT_EQ(j["sqp"]["relaxed"], true);
  EXPECT_EQ(j["sqp"]["first_feasible_iteration"], 2);
  EXPECT_EQ(j["goal_fate"], "GOAL_REFUSED");
  EXPECT_EQ(j["goal_seq"], 5u);
  EXPECT_EQ(j["status"], "PLAN_COLLISION_MITIGATION");
  EXPECT_EQ(j["state_seq"], 102u);
  EXPECT_TRUE(j["collision_velocity_person"].is_null());
  ASSERT_EQ(j["samples"].size(), 19u);
  EXPECT_DOUBLE_EQ(j["samples"][3]["cop"]["x"].get<double>(), 0.011 * 3);
  EXPECT_DOUBLE_EQ(j["samples"][3]["jerk"]["y"].get<double>(), -2.0 + 3);
  EXPECT_EQ(j["samples"][0].size(), 6u);
  EXPECT_EQ(j["footsteps"][1]["side"], "SIDE_RIGHT");
  EXPECT_EQ(j["footsteps"][0].size(), 5u);
  EXPECT_EQ(j["stats"]["levels"], 21u);
  EXPECT_EQ(j["stats"]["iterations_max"], 31u);
  EXPECT_EQ(j["stats"].size(), 7u);
  // Round trip through text.
  EXPECT_EQ(nlohmann::json::parse(j.dump()), j);
}
