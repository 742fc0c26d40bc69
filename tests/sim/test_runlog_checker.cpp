// scripts/check_runlog.py: accepts the logs the world writes, rejects
// tampered copies naming the check that failed.
#include "checker_util.hpp"
#include "fake_drivers.hpp"

#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>

using namespace safewalk::sim;
using namespace safewalk::sim::testing;
using nlohmann::json;

namespace {

const safewalk::planner::PlannerConfig kConfig;

// A standing robot hit by a person walking at 1 m/s (collision at t = 2.1 s).
std::filesystem::path collision_log(const std::filesystem::path& dir) {
  Scenario s = make_walk_scenario(Vec2(0.3, 0.0), 5.0);
  s.name = "collision";
  safewalk::planner::Person p;
  p.id = 9;
  p.position = Vec2(3.05, 0.3);
  p.velocity = Vec2(-1.0, -0.1);
  p.radius = 0.5;
  s.people.push_back(p);
  Script script;  // a small sideways sway that keeps the CoP in the foot
  script.jerk = [](const safewalk::planner::RobotState& st) {
    return Vec2(0.0, st.seq % 4 < 2 ? 0.2 : -0.2);
  };
  ScriptedDriver driver(script);
  const auto file = dir / "collision.jsonl";
  std::ofstream out(file);
  RunLogWriter log(out);
  World(s, kConfig).run(driver, &log);
  return file;
}

// The CoP leaves the foot at some sample: a logged failure.
std::filesystem::path cop_failure_log(const std::filesystem::path& dir) {
  Scenario s = make_walk_scenario(Vec2(0.3, 0.0), 3.0);
  Script script;
  script.jerk = [](const safewalk::planner::RobotState&) { return Vec2(10.0, 0.0); };
  ScriptedDriver driver(script);
  const auto file = dir / "cop.jsonl";
  std::ofstream out(file);
  RunLogWriter log(out);
  World(s, kConfig).run(driver, &log);
  return file;
}

// Index of the n-th line of `type` in `lines`.
std::size_t nth(const std::vector<json>& lines, const std::string& type, int n) {
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i]["type"] == type && n-- == 0) return i;
  return lines.size();
}

void expect_rejected(const std::vector<json>& lines, const std::filesystem::path& file,
                     const std::string& check) {
  write_lines(file, lines);
  const CheckResult r = check_runlog(file.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(check), std::string::npos) << "expected '" << check << "' in: " << r.output;
}

}  // namespace

TEST(RunLogChecker, AcceptsTheWorldsLogs) {
  const auto dir = scratch_dir("checker");
  const CheckResult a = check_runlog(collision_log(dir).string());
  EXPECT_EQ(a.status, 0) << a.output;
  EXPECT_NE(a.output.find("outcome collision"), std::string::npos) << a.output;
  const CheckResult b = check_runlog(cop_failure_log(dir).string());
  EXPECT_EQ(b.status, 0) << b.output;
  EXPECT_NE(b.output.find("outcome failure"), std::string::npos) << b.output;
}

TEST(RunLogChecker, RejectsTamperedLogs) {
  const auto dir = scratch_dir("checker-tampered");
  const auto good = read_lines(collision_log(dir));
  const auto bad = dir / "tampered.jsonl";

  auto lines = good;  // a CoP that is not com - com_acc / omega^2
  lines[nth(lines, "step", 5)]["cop"][0] = lines[nth(lines, "step", 5)]["cop"][0].get<double>() + 1e-3;
  expect_rejected(lines, bad, "cop (7.2b)");

  lines = good;  // a state that the jerk does not explain (CoP moved consistently)
  {
    auto& s = lines[nth(lines, "step", 6)];
    s["com"][1] = s["com"][1].get<double>() + 1e-3;
    s["cop"][1] = s["cop"][1].get<double>() + 1e-3;
  }
  expect_rejected(lines, bad, "dynamics (7.4)");

  lines = good;  // a different jerk than the one applied
  lines[nth(lines, "step", 3)]["jerk"][1] = 0.25;
  expect_rejected(lines, bad, "dynamics (7.4)");

  lines = good;  // the collision hidden
  lines.erase(lines.begin() + static_cast<long>(nth(lines, "event", 0)));
  expect_rejected(lines, bad, "collision");

  lines = good;  // wrong collision velocities
  lines[nth(lines, "event", 0)]["person_velocity"] = 0.5;
  expect_rejected(lines, bad, "collision");

  lines = good;  // a missing period
  lines.erase(lines.begin() + static_cast<long>(nth(lines, "step", 4)));
  expect_rejected(lines, bad, "time");

  lines = good;  // the support foot moved during a step
  lines[nth(lines, "step", 7)]["support"]["x"] = 0.01;
  expect_rejected(lines, bad, "support");

  lines = good;  // people teleporting
  lines[nth(lines, "step", 8)]["people"][0]["x"] = 1.0;
  expect_rejected(lines, bad, "crowd");

  lines = good;  // the summary lies
  lines.back()["states_sent"] = 1000;
  expect_rejected(lines, bad, "summary");

  auto cop = read_lines(cop_failure_log(dir));  // the CoP failure hidden
  cop.erase(cop.begin() + static_cast<long>(nth(cop, "event", 0)));
  cop.back()["outcome"] = "completed";
  expect_rejected(cop, bad, "7.11a");

  cop = read_lines(cop_failure_log(dir));  // a logged failure that did not happen
  {
    auto& s = cop[nth(cop, "step", 1)];
    json e = {{"type", "event"}, {"t", s["t"]}, {"kind", "failure"}, {"failure", "cop_outside_support"}};
    cop.insert(cop.begin() + static_cast<long>(nth(cop, "step", 1)) + 1, e);
  }
  expect_rejected(cop, bad, "7.11a");
}
