// The configurations and scenarios of the thesis's Safe SQP experiments
// (tables 8.7-8.9) through the real readers: the server's configuration
// reader (safewalk-server --config, safewalk-eval --config) and the scenario
// reader (safewalk-sim --scenario).
#include "safewalk/planner/config.hpp"
#include "safewalk/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace safewalk;

namespace {

std::string shipped(const std::string& relative) { return std::string(SAFEWALK_SOURCE_DIR) + "/" + relative; }

struct Table {
  const char* file;
  double step_duration_interval;  // s
  double step_rotation_interval;  // degrees
  double tau_min, tau_max;        // s
  planner::SqpMethod method;
  planner::SqpWarmStart warm_start;
};

constexpr double kExact = 1e-12;

}  // namespace

TEST(SqpConfigs, TableConfigurationsLoadWithTheirTiming) {
  const Table tables[] = {
      {"config/tables/8.7.yaml", 0.04, 0.0, 0.05, 0.15, planner::SqpMethod::Safe, planner::SqpWarmStart::Shifted},
      {"config/tables/8.8.yaml", 0.0, 30.0, 0.1, 0.1, planner::SqpMethod::Safe, planner::SqpWarmStart::Shifted},
      {"config/tables/8.9.yaml", 0.08, 30.0, 0.05, 0.15, planner::SqpMethod::Safe, planner::SqpWarmStart::TwoSteps},
  };
  const planner::PlannerConfig defaults;
  for (const Table& t : tables) {
    SCOPED_TRACE(t.file);
    planner::PlannerConfig c;
    ASSERT_NO_THROW(c = planner::load_config(shipped(t.file)));
    EXPECT_NEAR(c.mpc.step_duration_interval, t.step_duration_interval, kExact);
    EXPECT_NEAR(c.mpc.step_rotation_interval, t.step_rotation_interval, kExact);
    EXPECT_NEAR(c.mpc.tau_min, t.tau_min, kExact);
    EXPECT_NEAR(c.mpc.tau_max, t.tau_max, kExact);
    EXPECT_EQ(c.sqp.method, t.method);
    EXPECT_EQ(c.sqp.warm_start, t.warm_start);
    EXPECT_EQ(c.sqp.tolerance, 1e-6);  // epsilon of section 8.3.3
    // Every other parameter is tables 8.1-8.2's.
    EXPECT_EQ(c.mpc.tau, 0.1);
    EXPECT_EQ(c.mpc.samples_per_step, 8);
    EXPECT_EQ(c.mpc.horizon_samples, defaults.mpc.horizon_samples);
    EXPECT_EQ(c.robot.com_height, 0.8);
    EXPECT_EQ(c.robot.foot_length, defaults.robot.foot_length);
    EXPECT_EQ(c.robot.foot_width, defaults.robot.foot_width);
    EXPECT_EQ(c.crowd.fov, defaults.crowd.fov);
  }
}

TEST(SqpConfigs, ExperimentScenariosLoad) {
  struct Expected {
    const char* file;
    int persons;
    double speed;        // m/s along -x
    double lateral_std;  // m/s
  };
  const Expected scenarios[] = {
      {"config/scenarios/fast_crowd.yaml", 16, 1.5, 0.4},
      {"config/scenarios/turning_crowd.yaml", 20, 0.5, 0.5},
      {"config/scenarios/sqp_walk.yaml", 0, 0.0, 0.0},
      {"config/scenarios/sqp_crowd.yaml", 10, 0.5, 0.2},
  };
  for (const Expected& e : scenarios) {
    SCOPED_TRACE(e.file);
    sim::Scenario s;
    ASSERT_NO_THROW(s = sim::load_scenario(shipped(e.file)));
    EXPECT_EQ(s.duration, 20.0);
    ASSERT_EQ(s.goals.size(), 1u);
    EXPECT_EQ(s.goals[0].goal.velocity, planner::Vec2(0.5, 0.0));
    const std::vector<planner::Person> people = sim::initial_crowd(s);
    EXPECT_EQ(static_cast<int>(people.size()), e.persons);
    if (e.persons == 0) continue;
    // The generated crowd: everybody at -speed along x, lateral speeds of the
    // given spread (the sample's standard deviation, loosely).
    double sum = 0.0, sum2 = 0.0;
    for (const auto& p : people) {
      EXPECT_NEAR(p.velocity.x(), -e.speed, kExact);
      sum += p.velocity.y();
      sum2 += p.velocity.y() * p.velocity.y();
    }
    const double n = static_cast<double>(people.size());
    const double std_dev = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
    EXPECT_GT(std_dev, 0.3 * e.lateral_std);
    EXPECT_LT(std_dev, 2.0 * e.lateral_std);
  }
}
