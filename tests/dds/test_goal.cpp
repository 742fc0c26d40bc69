// Writer::write_when_matched over DDS loopback: a goal written with no reader
// matched fails loudly and is not written (a late joiner of the transient
// local goal topic gets nothing); with a reader it returns once the reader
// has the goal.
#include "dds_test_support.hpp"

#include "safewalk/client/node.hpp"

#include <gtest/gtest.h>

using namespace std::chrono_literals;
namespace client = safewalk::client;
using safewalk::test::private_domain_id;

TEST(dds_goal, a_goal_nobody_hears_fails_loudly_and_is_not_written) {
  const int domain = private_domain_id();
  client::Node robot(domain);
  client::Writer<safewalk::WalkGoal> goals(robot);
  try {
    goals.write_when_matched(safewalk::test::velocity_goal("robot", 1, 0.3), 300ms);
    FAIL() << "write_when_matched returned with no reader matched";
  } catch (const client::DdsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no reader of safewalk/goal matched on domain " + std::to_string(domain)),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("is safewalk-server running"), std::string::npos) << what;
  }
  // The goal topic is transient local: a goal written before would reach this late reader.
  client::Node server(domain);
  client::Reader<safewalk::WalkGoal> reader(server);
  ASSERT_TRUE(reader.wait_for_match(5s));
  EXPECT_FALSE(reader.wait_for_sample(500ms).has_value());
}

TEST(dds_goal, a_matched_goal_is_received_when_the_write_returns) {
  const int domain = private_domain_id();
  client::Node server(domain);
  client::Reader<safewalk::WalkGoal> reader(server);
  client::Node robot(domain);
  client::Writer<safewalk::WalkGoal> goals(robot);
  goals.write_when_matched(safewalk::test::velocity_goal("robot", 7, 0.3), 5s);
  const auto goal = reader.wait_for_sample(2s);
  ASSERT_TRUE(goal.has_value());
  EXPECT_EQ(goal->seq(), 7u);
  EXPECT_DOUBLE_EQ(goal->velocity().x(), 0.3);
}

// Two readers wanted, one there: refused, with the count in the message.
TEST(dds_goal, fewer_readers_than_asked_fail) {
  const int domain = private_domain_id();
  client::Node server(domain);
  client::Reader<safewalk::WalkGoal> reader(server);
  client::Node robot(domain);
  client::Writer<safewalk::WalkGoal> goals(robot);
  ASSERT_TRUE(goals.wait_for_match(5s));
  try {
    goals.write_when_matched(safewalk::test::velocity_goal("robot", 1, 0.3), 300ms, 2);
    FAIL() << "write_when_matched returned with one of two readers";
  } catch (const client::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("(1 of 2)"), std::string::npos) << e.what();
  }
}
