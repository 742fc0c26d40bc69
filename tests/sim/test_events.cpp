// The events' one builder (EventRecord's named constructors): each sets its
// kind and exactly its fields, and the run log writes the kind's name and
// those fields.
#include "safewalk/sim/events.hpp"
#include "safewalk/sim/run_log.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>
#include <sstream>

using namespace safewalk::sim;
using nlohmann::json;

namespace {

json logged(const EventRecord& e) {
  std::ostringstream text;
  RunLogWriter(text).event(e);
  return json::parse(text.str());
}

std::set<std::string> keys(const json& j) {
  std::set<std::string> k;
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

CollisionInfo a_hit() {
  CollisionInfo hit;
  hit.person_id = 4;
  hit.time = 2.5;
  hit.contact.colliding = true;
  hit.contact.distance = 0.93;
  hit.contact.clearance = -0.07;
  hit.contact.normal = Vec2(0.6, -0.8);
  hit.contact.robot_velocity = 0.25;
  hit.contact.person_velocity = 0.75;
  return hit;
}

}  // namespace

TEST(Events, KindNamesAreTheLogsStrings) {
  EXPECT_STREQ(to_string(EventKind::Collision), "collision");
  EXPECT_STREQ(to_string(EventKind::Failure), "failure");
  EXPECT_STREQ(to_string(EventKind::Alarm), "alarm");
  EXPECT_STREQ(to_string(EventKind::GoalReached), "goal_reached");
}

TEST(Events, CollisionCarriesTheContact) {
  const EventRecord e = EventRecord::collided(a_hit(), "person 4 within D_robot + D_person");
  EXPECT_EQ(e.kind, EventKind::Collision);
  EXPECT_EQ(e.t, 2.5);
  EXPECT_EQ(e.failure, FailureKind::Collision);
  EXPECT_EQ(e.margin, -0.07);
  ASSERT_TRUE(e.collision.has_value());
  EXPECT_EQ(e.collision->person_id, 4u);

  const json j = logged(e);
  EXPECT_EQ(keys(j), (std::set<std::string>{"type", "t", "kind", "person_id", "distance", "penetration", "normal",
                                            "robot_velocity", "person_velocity", "detail"}));
  EXPECT_EQ(j["type"], "event");
  EXPECT_EQ(j["kind"], "collision");
  EXPECT_EQ(j["person_id"], 4);
  EXPECT_EQ(j["distance"], 0.93);
  EXPECT_EQ(j["penetration"], 0.07);
  EXPECT_EQ(j["normal"], json::array({0.6, -0.8}));
  EXPECT_EQ(j["robot_velocity"], 0.25);
  EXPECT_EQ(j["person_velocity"], 0.75);
  EXPECT_EQ(j["detail"], "person 4 within D_robot + D_person");
}

TEST(Events, FailureCarriesItsKindConstraintAndMargin) {
  const EventRecord e = EventRecord::failed(1.2, FailureKind::ComOutsideRegion, "row 2", -0.003);
  EXPECT_EQ(e.kind, EventKind::Failure);
  EXPECT_EQ(e.failure, FailureKind::ComOutsideRegion);
  EXPECT_FALSE(e.collision.has_value());
  EXPECT_FALSE(e.clearance.has_value());
  const json j = logged(e);
  EXPECT_EQ(keys(j), (std::set<std::string>{"type", "t", "kind", "failure", "constraint", "margin", "detail"}));
  EXPECT_EQ(j["kind"], "failure");
  EXPECT_EQ(j["t"], 1.2);
  EXPECT_EQ(j["failure"], "com_outside_region");
  EXPECT_EQ(j["constraint"], "7.11b");
  EXPECT_EQ(j["margin"], -0.003);
  EXPECT_EQ(j["detail"], "row 2");

  // A planner failure has no margin: 0.
  EXPECT_EQ(logged(EventRecord::failed(0.0, FailureKind::PlannerSilent, "no plan"))["margin"], 0.0);
}

TEST(Events, ObstacleContactIsAFailureWithItsClearanceAndNearestPoint) {
  const EventRecord e = EventRecord::obstacle_contact(0.4, "into the wall", -0.02, Vec2(1.5, 0.25));
  EXPECT_EQ(e.kind, EventKind::Failure);
  EXPECT_EQ(e.failure, FailureKind::ObstacleContact);
  EXPECT_EQ(e.margin, -0.02);
  const json j = logged(e);
  EXPECT_EQ(keys(j), (std::set<std::string>{"type", "t", "kind", "failure", "constraint", "margin", "detail",
                                            "clearance", "nearest"}));
  EXPECT_EQ(j["failure"], "obstacle_contact");
  EXPECT_EQ(j["clearance"], -0.02);
  EXPECT_EQ(j["nearest"], json::array({1.5, 0.25}));
}

TEST(Events, AlarmAndGoalReached) {
  const EventRecord a = EventRecord::alarm(3.0, 7, safewalk::planner::PlanStatus::EmergencyStop);
  EXPECT_EQ(a.kind, EventKind::Alarm);
  EXPECT_EQ(a.failure, FailureKind::None);
  const json ja = logged(a);
  EXPECT_EQ(keys(ja), (std::set<std::string>{"type", "t", "kind", "collision_delay", "status"}));
  EXPECT_EQ(ja["kind"], "alarm");
  EXPECT_EQ(ja["collision_delay"], 7);
  EXPECT_EQ(ja["status"], safewalk::planner::to_string(safewalk::planner::PlanStatus::EmergencyStop));

  const EventRecord g = EventRecord::goal_reached(4.5, Vec2(5.0, -0.1));
  EXPECT_EQ(g.kind, EventKind::GoalReached);
  EXPECT_EQ(g.failure, FailureKind::None);
  const json jg = logged(g);
  EXPECT_EQ(keys(jg), (std::set<std::string>{"type", "t", "kind", "com"}));
  EXPECT_EQ(jg["kind"], "goal_reached");
  EXPECT_EQ(jg["t"], 4.5);
  EXPECT_EQ(jg["com"], json::array({5.0, -0.1}));
}
