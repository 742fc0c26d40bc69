// scripts/check_runlog.py on version 3 logs: each period's own tau, walking
// feet within [N_s tau_min, N_s tau_max], the constraints in rotated foot
// frames, feet that do not overlap, every fresh plan against the
// constraints at its tau and yaws.
//
// The good log is a walk of the real planner (fixed timing), turned into a
// log of rotated feet and a longer tau by two exact symmetries of the LIP
// model: a rotation of the world by kYaw (every foot's theta grows by kYaw),
// and a time scaling by kScale (t, tau, durations x s; velocities / s,
// accelerations / s^2, jerks / s^3; com_height x s^2 keeps omega tau, so the
// CoP and the capture point do not move). The header keeps the nominal tau
// 0.1 s: a checker that used it instead of the lines' 0.12 s would fail.
#include "checker_util.hpp"

#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk::sim;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

constexpr double kYaw = 0.6;         // rad, the world's rotation
constexpr double kScale = 1.2;       // time scaling: tau 0.1 s -> 0.12 s
constexpr double kTauMin = 0.08;     // s, the header's timing bounds of the scaled log
constexpr double kTauMax = 0.12;     // s
constexpr double kWalkDuration = 6.0;  // s
constexpr double kMatch = 1e-9;      // m, rad: "this footstep is that one"

std::vector<json> walk_lines(const std::filesystem::path& dir) {
  Scenario scenario = make_walk_scenario(Vec2(0.4, 0.1), kWalkDuration);
  const safewalk::planner::PlannerConfig config;
  WorldOptions options;
  options.logged_plan_samples = -1;  // every sample: the plan check sees every CoP
  World world(scenario, config, options);
  safewalk::planner::Planner planner(config, world.map());
  InProcessDriver driver(planner);
  const auto file = dir / "walk.jsonl";
  {
    std::ofstream out(file);
    RunLogWriter log(out);
    (void)world.run(driver, &log);
  }
  return read_lines(file);
}

json rotated(const json& v, double scale) {
  const double c = std::cos(kYaw), s = std::sin(kYaw);
  const double x = v[0].get<double>(), y = v[1].get<double>();
  return json::array({(c * x - s * y) / scale, (s * x + c * y) / scale});
}

void transform_foot(json& f) {
  const json p = rotated(json::array({f["x"], f["y"]}), 1.0);
  f["x"] = p[0];
  f["y"] = p[1];
  f["theta"] = f["theta"].get<double>() + kYaw;
  f["start_time"] = f["start_time"].get<double>() * kScale;
  f["duration"] = f["duration"].get<double>() * kScale;
}

void scale_time(json& v) {
  if (v.is_number()) v = v.get<double>() * kScale;
}

// The log of the same walk, rotated by kYaw and slowed down by kScale.
std::vector<json> turned_and_slowed(std::vector<json> lines) {
  for (auto& l : lines) {
    if (l["type"] == "header") {
      l["robot"]["com_height"] = l["robot"]["com_height"].get<double>() * kScale * kScale;
      l["timing"]["tau_min"] = kTauMin;
      l["timing"]["tau_max"] = kTauMax;
      scale_time(l["duration"]);
    } else if (l["type"] == "step") {
      scale_time(l["t"]);
      scale_time(l["tau"]);
      scale_time(l["step_elapsed"]);
      l["com"] = rotated(l["com"], 1.0);
      l["cop"] = rotated(l["cop"], 1.0);
      l["com_vel"] = rotated(l["com_vel"], kScale);
      l["com_acc"] = rotated(l["com_acc"], kScale * kScale);
      if (!l["jerk"].is_null()) l["jerk"] = rotated(l["jerk"], kScale * kScale * kScale);
      transform_foot(l["support"]);
      if (!l["next_footstep"].is_null()) transform_foot(l["next_footstep"]);
      for (auto& f : l["plan_footsteps"]) transform_foot(f);
      for (auto& p : l["plan"]) {
        scale_time(p["t"]);
        p["com"] = rotated(p["com"], 1.0);
        p["cop"] = rotated(p["cop"], 1.0);
      }
      for (auto& c : l["horizon"]) c = rotated(c, 1.0);
    } else if (l["type"] == "event") {
      scale_time(l["t"]);
    }
  }
  return lines;
}

bool same_foot(const json& a, const json& b) {
  return a["side"] == b["side"] && std::abs(a["x"].get<double>() - b["x"].get<double>()) <= kMatch &&
         std::abs(a["y"].get<double>() - b["y"].get<double>()) <= kMatch &&
         std::abs(a["theta"].get<double>() - b["theta"].get<double>()) <= kMatch;
}

// The step lines' distinct support feet, in order.
std::vector<json> supports(const std::vector<json>& lines) {
  std::vector<json> feet;
  for (const auto& l : lines)
    if (l["type"] == "step" && (feet.empty() || !same_foot(feet.back(), l["support"]))) feet.push_back(l["support"]);
  return feet;
}

// Applies `edit` to every copy of `foot` in the step lines (support, next
// footstep, and with `in_plans` the plans' footsteps).
template <class Edit>
void edit_foot(std::vector<json>& lines, const json& foot, Edit edit, bool in_plans = true) {
  for (auto& l : lines) {
    if (l["type"] != "step") continue;
    if (same_foot(l["support"], foot)) edit(l["support"]);
    if (!l["next_footstep"].is_null() && same_foot(l["next_footstep"], foot)) edit(l["next_footstep"]);
    if (!in_plans) continue;
    for (auto& f : l["plan_footsteps"])
      if (same_foot(f, foot)) edit(f);
  }
}

// `foot` turned by kOverlapTurn and moved level with `previous`, kCloseLateral
// to its side (beyond w + d0 = 0.15 m: (7.11c) still holds): the two boxes
// overlap (by about 0.054 m across the previous foot).
constexpr double kOverlapTurn = 1.0;     // rad
constexpr double kCloseLateral = 0.155;  // m
void turn_level(json& foot, const json& previous) {
  const double th = previous["theta"].get<double>();
  const double dx = foot["x"].get<double>() - previous["x"].get<double>();
  const double dy = foot["y"].get<double>() - previous["y"].get<double>();
  const double lateral = std::copysign(kCloseLateral, -std::sin(th) * dx + std::cos(th) * dy);
  foot["x"] = previous["x"].get<double>() - std::sin(th) * lateral;
  foot["y"] = previous["y"].get<double>() + std::cos(th) * lateral;
  foot["theta"] = foot["theta"].get<double>() + kOverlapTurn;
}

// The state checks alone: no fresh plan's predictions to check.
std::vector<json> without_plan_checks(std::vector<json> lines) {
  for (auto& l : lines)
    if (l["type"] == "step") l["sqp"] = nullptr;
  return lines;
}

std::size_t step_line(const std::vector<json>& lines, int n) {
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i]["type"] == "step" && n-- == 0) return i;
  return lines.size();
}

CheckResult check_lines(const std::vector<json>& lines, const std::filesystem::path& file) {
  write_lines(file, lines);
  return check_runlog(file.string());
}

void expect_rejected(const std::vector<json>& lines, const std::filesystem::path& file, const std::string& check,
                     const std::string& not_check = "") {
  // One file per broken log, named after the check, kept for a look.
  const auto named = file.parent_path() / (file.stem().string() + "-" + std::to_string(std::hash<std::string>{}(check)) + ".jsonl");
  const CheckResult r = check_lines(lines, named);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(check), std::string::npos) << "expected '" << check << "' in: " << r.output;
  if (!not_check.empty()) {
    EXPECT_EQ(r.output.find(not_check), std::string::npos) << "not expected '" << not_check << "' in: " << r.output;
  }
}

}  // namespace

TEST(RunLogCheckerTiming, AcceptsRotatedFeetAndTheLinesTau) {
  const auto dir = scratch_dir("checker-timing");
  const auto walk = walk_lines(dir);
  ASSERT_EQ(walk.back()["outcome"], "completed");
  ASSERT_GE(supports(walk).size(), 6u);  // a walk of several steps
  const auto file = dir / "turned.jsonl";
  const auto good = turned_and_slowed(walk);
  const CheckResult r = check_lines(good, file);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(good[step_line(good, 3)]["tau"], 0.1 * kScale);
  EXPECT_EQ(good[0]["tau"], 0.1);
  // The same log read with the header's tau (version 2) fails its dynamics.
  auto as_v2 = good;
  as_v2[0]["version"] = 2;
  expect_rejected(as_v2, file, "time");
}

TEST(RunLogCheckerTiming, RejectsBrokenTimingAndFeet) {
  const auto dir = scratch_dir("checker-timing-broken");
  const auto good = turned_and_slowed(walk_lines(dir));
  const auto file = dir / "broken.jsonl";
  const auto feet = supports(good);

  {  // a period's tau that its jerk does not explain (the times still add up)
    auto lines = good;
    const std::size_t k = step_line(lines, 12);
    const double wrong = 0.11, shift = wrong - lines[k]["tau"].get<double>();
    lines[k]["tau"] = wrong;
    for (std::size_t i = k + 1; i < lines.size(); ++i)
      if (lines[i].contains("t") && lines[i]["type"] != "summary") lines[i]["t"] = lines[i]["t"].get<double>() + shift;
    expect_rejected(lines, file, "dynamics (7.4)");
  }
  {  // a walking foot of 0.5 s: shorter than N_s tau_min = 0.64 s
    auto lines = good;
    edit_foot(lines, feet[3], [](json& f) { f["duration"] = 0.5; }, false);
    expect_rejected(lines, file, "duration");
  }
  {  // the header's bounds: every foot of 0.96 s is too long for tau_max 0.1 s
    auto lines = good;
    lines[0]["timing"]["tau_max"] = 0.1;
    expect_rejected(lines, file, "duration");
  }
  {  // a CoP outside a rotated foot: the same walk on narrower feet
    auto lines = without_plan_checks(good);
    lines[0]["robot"]["foot_width"] = 0.08;
    expect_rejected(lines, file, "7.11a");
  }
  {  // a foot turned by 1 rad against the previous one, level with it: the boxes overlap
    auto lines = without_plan_checks(good);
    edit_foot(lines, feet[4], [&](json& f) { turn_level(f, feet[3]); });
    expect_rejected(lines, file, "overlap", "plan (");
  }
  {  // ... and the plans that preview it (from the previous foot, before the
     // robot steps on it) are caught first
    auto lines = good;
    edit_foot(lines, feet[4], [&](json& f) { turn_level(f, feet[3]); }, false);
    for (auto& l : lines) {
      if (l["type"] != "step" || !same_foot(l["support"], feet[3])) continue;
      auto& previews = l["plan_footsteps"];
      for (std::size_t i = 1; i < previews.size(); ++i) {
        if (!same_foot(previews[i - 1], feet[3])) continue;
        turn_level(previews[i], feet[3]);
        l["next_footstep"] = previews[i];
      }
    }
    expect_rejected(lines, file, "plan (overlap)");
  }
  {  // a plan whose predicted CoP leaves its (rotated) foot
    auto lines = good;
    auto& plan = lines[step_line(lines, 15)]["plan"];
    ASSERT_GE(plan.size(), 4u);
    plan[3]["cop"][0] = plan[3]["cop"][0].get<double>() + 0.2;
    expect_rejected(lines, file, "plan (7.11a)");
  }
}
