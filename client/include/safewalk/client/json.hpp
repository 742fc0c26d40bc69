// safewalk::client — JSON encoding of the wire types (what safewalk-listen
// prints, one object per line). Every IDL field appears under its IDL name;
// Vec2 is {"x": .., "y": ..}; enums are their IDL names ("PLAN_WALKING",
// "SIDE_LEFT", "UNKNOWN(<n>)" when out of range); a non-finite number is null
// (JSON has no NaN).
//
// from_json is the exact inverse, and strict: every field must be there
// (robot_id too), no other field may be; numbers are JSON numbers (null reads
// as NaN, so that the planner refuses the input with its own message);
// integers are JSON integers within the field's range; enums are their IDL
// names. Anything else throws JsonError, whose message starts with the
// field's path: "goal.velocity.x: expected a number, got \"fast\"".
// (Out-of-range enums print as "UNKNOWN(<n>)", which from_json refuses, and
// +-inf prints as null, which reads back as NaN.)
#pragma once

#include "safewalk.h"  // generated

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

namespace safewalk::client {

nlohmann::json to_json(const safewalk::Vec2& v);
nlohmann::json to_json(const safewalk::Footstep& f);
nlohmann::json to_json(const safewalk::Person& p);
nlohmann::json to_json(const safewalk::PlanSample& s);
nlohmann::json to_json(const safewalk::SolveStats& s);
nlohmann::json to_json(const safewalk::SqpStats& q);
nlohmann::json to_json(const safewalk::RobotState& s);
nlohmann::json to_json(const safewalk::CrowdObservation& c);
nlohmann::json to_json(const safewalk::WalkGoal& g);
nlohmann::json to_json(const safewalk::WalkPlan& p);
nlohmann::json to_json(const safewalk::ServerDiagnostics& d);

/// A JSON value is not the wire type asked for; what() names the field path.
class JsonError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// `path` is the name the error messages give the value itself (its fields
// are "<path>.<field>", its sequences' items "<path>.<field>[i]").
void from_json(const nlohmann::json& j, safewalk::Vec2& out, const std::string& path = "vec2");
void from_json(const nlohmann::json& j, safewalk::Footstep& out, const std::string& path = "footstep");
void from_json(const nlohmann::json& j, safewalk::Person& out, const std::string& path = "person");
void from_json(const nlohmann::json& j, safewalk::PlanSample& out, const std::string& path = "sample");
void from_json(const nlohmann::json& j, safewalk::SolveStats& out, const std::string& path = "stats");
void from_json(const nlohmann::json& j, safewalk::SqpStats& out, const std::string& path = "sqp");
void from_json(const nlohmann::json& j, safewalk::RobotState& out, const std::string& path = "state");
void from_json(const nlohmann::json& j, safewalk::CrowdObservation& out, const std::string& path = "crowd");
void from_json(const nlohmann::json& j, safewalk::WalkGoal& out, const std::string& path = "goal");
void from_json(const nlohmann::json& j, safewalk::WalkPlan& out, const std::string& path = "plan");
void from_json(const nlohmann::json& j, safewalk::ServerDiagnostics& out, const std::string& path = "diagnostics");

/// The same, returning the value: from_json<safewalk::WalkGoal>(j, "goal").
template <class T>
T from_json(const nlohmann::json& j, const std::string& path) {
  T out;
  from_json(j, out, path);
  return out;
}

}  // namespace safewalk::client
