// safewalk::client — JSON encoding of the wire types (what safewalk-listen
// prints, one object per line). Every IDL field appears under its IDL name;
// Vec2 is {"x": .., "y": ..}; enums are their IDL names ("PLAN_WALKING",
// "SIDE_LEFT", "UNKNOWN(<n>)" when out of range); a non-finite number is null
// (JSON has no NaN).
#pragma once

#include "safewalk.h"  // generated

#include <nlohmann/json.hpp>

namespace safewalk::client {

nlohmann::json to_json(const safewalk::Vec2& v);
nlohmann::json to_json(const safewalk::Footstep& f);
nlohmann::json to_json(const safewalk::Person& p);
nlohmann::json to_json(const safewalk::PlanSample& s);
nlohmann::json to_json(const safewalk::SolveStats& s);
nlohmann::json to_json(const safewalk::RobotState& s);
nlohmann::json to_json(const safewalk::CrowdObservation& c);
nlohmann::json to_json(const safewalk::WalkGoal& g);
nlohmann::json to_json(const safewalk::WalkPlan& p);
nlohmann::json to_json(const safewalk::ServerDiagnostics& d);

}  // namespace safewalk::client
