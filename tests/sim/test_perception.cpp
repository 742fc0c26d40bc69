// The sensor model (sim/perception.hpp) against its definitions: noise's
// sample mean and standard deviation, the miss rate (independent and
// persistent), latency's stamp and positions, occlusion by a person (geometry
// worked out by hand) and by a wall of a small map, the coverage counts of a
// hand-made case, the same seed giving the same observations, the defaults
// giving exactly the people within range; the scenario keys and their errors;
// the world sending the sensor's observations.
#include "fake_drivers.hpp"

#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/sim/perception.hpp"
#include "safewalk/sim/scenario.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <set>
#include <vector>

using namespace safewalk;
using namespace safewalk::sim;
using namespace safewalk::sim::testing;

namespace {

constexpr double kTau = 0.1;           // s
constexpr double kPersonRadius = 0.5;  // m
constexpr int kHorizon = 18;           // samples

Person person(std::uint32_t id, double x, double y, double vx = 0.0, double vy = 0.0) {
  Person p;
  p.id = id;
  p.position = Vec2(x, y);
  p.velocity = Vec2(vx, vy);
  p.radius = kPersonRadius;
  return p;
}

Sensor sensor_of(const SensorModel& m, std::uint64_t seed = 1, double dp = 0.0, double dv = 0.0,
                 std::shared_ptr<const obstacles::ObstacleMap> map = nullptr, int horizon = kHorizon) {
  PerceptionParams params;
  params.sensor = m;
  return Sensor(params, seed, kPersonRadius, std::move(map), dp, dv, horizon);
}

std::set<std::uint32_t> ids(const SensedCrowd& c) {
  std::set<std::uint32_t> out;
  for (const auto& p : c.people) out.insert(p.id);
  return out;
}

// A wall x in [2, 2.2], y in [-2, 2], 2 m high (the body band is below 1.5 m).
std::shared_ptr<const obstacles::ObstacleMap> small_wall_map() {
  const std::string yaml =
      "resolution: 0.05\nbounds: {min: [-1, -3, -0.05], max: [8, 3, 2.5]}\n"
      "floor: {thickness: 0.05}\nobstacles:\n  - {type: wall, from: [2.1, -2.0], to: [2.1, 2.0], "
      "thickness: 0.2, height: 2.0}\n";
  const auto tree = obstacles::build_octree(obstacles::parse_map_description(yaml, "wall"));
  return obstacles::make_map(*tree, obstacles::MapOptions{}, "small_wall");
}

struct Moments {
  double mean = 0.0, std = 0.0;
};
Moments moments(const std::vector<double>& v) {
  Moments m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.std += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(m.std / static_cast<double>(v.size() - 1));
  return m;
}

}  // namespace

// Noise: the reported minus the true position/velocity, per axis, has mean 0
// and the configured standard deviation (within 4 standard errors: sigma /
// sqrt(n) for the mean, sigma / sqrt(2 n) for the std of a normal).
TEST(Perception, NoiseHasTheConfiguredMeanAndStd) {
  SensorModel m;
  m.position_noise = 0.05;
  m.velocity_noise = 0.1;
  Sensor s = sensor_of(m, 7);
  const std::vector<Person> truth = {person(1, 3.0, 1.0, -0.5, 0.2), person(2, -2.0, 4.0, 0.3, 0.0)};
  std::vector<double> ex, ey, evx, evy;
  constexpr int kPeriods = 5000;
  for (int k = 0; k < kPeriods; ++k) {
    const SensedCrowd c = s.observe(k * kTau, Vec2::Zero(), truth);
    ASSERT_EQ(c.people.size(), truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      ex.push_back(c.people[i].position.x() - truth[i].position.x());
      ey.push_back(c.people[i].position.y() - truth[i].position.y());
      evx.push_back(c.people[i].velocity.x() - truth[i].velocity.x());
      evy.push_back(c.people[i].velocity.y() - truth[i].velocity.y());
    }
  }
  const double n = static_cast<double>(ex.size());
  for (const auto& [errors, sigma] : {std::pair{&ex, 0.05}, {&ey, 0.05}, {&evx, 0.1}, {&evy, 0.1}}) {
    const Moments mo = moments(*errors);
    EXPECT_NEAR(mo.mean, 0.0, 4.0 * sigma / std::sqrt(n));
    EXPECT_NEAR(mo.std, sigma, 4.0 * sigma / std::sqrt(2.0 * n));
  }
  // x and y are independent draws: their sample correlation is ~0.
  double cxy = 0.0;
  for (std::size_t i = 0; i < ex.size(); ++i) cxy += ex[i] * ey[i];
  EXPECT_NEAR(cxy / n / (0.05 * 0.05), 0.0, 4.0 / std::sqrt(n));
}

// Independent misses: the share of missed (person, period) pairs is the
// probability (4 binomial standard errors); the counts match.
TEST(Perception, IndependentMissRate) {
  SensorModel m;
  m.miss_probability = 0.2;
  Sensor s = sensor_of(m, 11);
  std::vector<Person> truth;
  for (std::uint32_t i = 1; i <= 10; ++i) truth.push_back(person(i, 0.9 * i, 0.0));  // within the 10 m range
  constexpr int kPeriods = 2000;
  std::size_t reported = 0;
  for (int k = 0; k < kPeriods; ++k) reported += s.observe(k * kTau, Vec2::Zero(), truth).people.size();
  const double n = static_cast<double>(kPeriods * truth.size());
  const double rate = 1.0 - static_cast<double>(reported) / n;
  EXPECT_NEAR(rate, 0.2, 4.0 * std::sqrt(0.2 * 0.8 / n));
  EXPECT_EQ(s.stats().missed + s.stats().reported, static_cast<std::uint64_t>(n));
  EXPECT_EQ(s.stats().reported, reported);
}

// Persistent misses: a loss lasts miss_periods periods, so every stretch of
// missed periods is a multiple of it, and the missed share is the renewal
// process's p L / (p L + 1 - p).
TEST(Perception, PersistentMissesLastTheirPeriods) {
  SensorModel m;
  m.miss_probability = 0.1;
  m.miss_periods = 3;
  Sensor s = sensor_of(m, 5);
  const std::vector<Person> truth = {person(1, 3.0, 0.0)};
  constexpr int kPeriods = 60000;
  std::vector<bool> seen;
  for (int k = 0; k < kPeriods; ++k) seen.push_back(!s.observe(k * kTau, Vec2::Zero(), truth).people.empty());
  int stretch = 0, missed = 0;
  for (int k = 0; k < kPeriods; ++k) {
    if (!seen[k]) {
      ++stretch;
      ++missed;
    } else if (stretch > 0) {
      EXPECT_EQ(stretch % 3, 0) << "a stretch of " << stretch << " missed periods ending at " << k;
      stretch = 0;
    }
  }
  const double expected = 0.1 * 3 / (0.1 * 3 + 1 - 0.1);  // 0.25
  EXPECT_NEAR(static_cast<double>(missed) / kPeriods, expected, 0.015);
}

// Enabling noise changes neither who is missed (one stream, the same draws
// for everybody every period) nor the people given; the same seed gives the
// same observations, another seed others.
TEST(Perception, SameSeedSameObservationsAndSeparateEffects) {
  SensorModel misses;
  misses.miss_probability = 0.3;
  SensorModel noisy = misses;
  noisy.position_noise = 0.1;
  noisy.velocity_noise = 0.2;
  Sensor a = sensor_of(misses, 3), b = sensor_of(noisy, 3), c = sensor_of(noisy, 3), d = sensor_of(noisy, 4);
  std::vector<Person> truth;
  for (std::uint32_t i = 1; i <= 8; ++i) truth.push_back(person(i, 1.0 * i, 0.5 * i, -0.5, 0.0));
  const std::vector<Person> before = truth;
  int differ = 0;
  for (int k = 0; k < 200; ++k) {
    const SensedCrowd ra = a.observe(k * kTau, Vec2::Zero(), truth);
    const SensedCrowd rb = b.observe(k * kTau, Vec2::Zero(), truth);
    const SensedCrowd rc = c.observe(k * kTau, Vec2::Zero(), truth);
    const SensedCrowd rd = d.observe(k * kTau, Vec2::Zero(), truth);
    EXPECT_EQ(ids(ra), ids(rb)) << "period " << k;
    ASSERT_EQ(rb.people.size(), rc.people.size());
    for (std::size_t i = 0; i < rb.people.size(); ++i) {
      EXPECT_EQ(rb.people[i].position, rc.people[i].position);
      EXPECT_EQ(rb.people[i].velocity, rc.people[i].velocity);
    }
    if (ids(rb) != ids(rd)) ++differ;
  }
  EXPECT_GT(differ, 0);
  for (std::size_t i = 0; i < truth.size(); ++i) EXPECT_EQ(truth[i].position, before[i].position);
}

// The defaults are perfect perception: exactly perceive() (the people whose
// body meets the range circle), stamped now, whatever the seed.
TEST(Perception, DefaultsAreThePeopleWithinRange) {
  PerceptionParams params;
  params.range = 4.0;
  Sensor s(params, 99, kPersonRadius, nullptr, 0.0, 0.0, kHorizon);
  PortableRng rng(1);
  for (int k = 0; k < 50; ++k) {
    std::vector<Person> truth;
    for (std::uint32_t i = 1; i <= 12; ++i)
      truth.push_back(person(i, rng.uniform(-8, 8), rng.uniform(-8, 8), rng.normal(0, 1), rng.normal(0, 1)));
    const Vec2 com(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const SensedCrowd c = s.observe(k * kTau, com, truth);
    EXPECT_EQ(c.stamp, k * kTau);
    const std::vector<Person> expected = perceive(truth, com, 4.0, kPersonRadius);
    ASSERT_EQ(c.people.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ(c.people[i].id, expected[i].id);
      EXPECT_EQ(c.people[i].position, expected[i].position);
      EXPECT_EQ(c.people[i].velocity, expected[i].velocity);
    }
  }
}

// Latency: the observation of period k is the world of period k - L, stamped
// with its time; before L periods, the first period's world.
TEST(Perception, LatencyStampsAndPositions) {
  SensorModel m;
  m.latency = 0.3;  // 3 periods
  Sensor s = sensor_of(m);
  for (int k = 0; k < 10; ++k) {
    const double t = k * kTau;
    const std::vector<Person> truth = {person(1, 5.0 - 0.5 * t, 0.0, -0.5, 0.0)};
    const SensedCrowd c = s.observe(t, Vec2(0.1 * k, 0.0), truth);
    const int then = std::max(0, k - 3);
    EXPECT_DOUBLE_EQ(c.stamp, then * kTau) << "period " << k;
    ASSERT_EQ(c.people.size(), 1u);
    EXPECT_DOUBLE_EQ(c.people[0].position.x(), 5.0 - 0.5 * then * kTau) << "period " << k;
  }
}

// Latency takes the robot's position then too: a person 4.4 m ahead of the
// CoM now but out of the 4 m range of where the CoM was 2 periods ago.
TEST(Perception, LatencyUsesTheSensorPositionThen) {
  PerceptionParams params;
  params.range = 4.0;
  params.sensor.latency = 0.2;
  Sensor s(params, 1, kPersonRadius, nullptr, 0.0, 0.0, kHorizon);
  const std::vector<Person> truth = {person(1, 5.0, 0.0)};
  EXPECT_TRUE(s.observe(0.0, Vec2(0.0, 0.0), truth).people.empty());  // 5 > 4 + 0.5
  EXPECT_TRUE(s.observe(0.1, Vec2(0.3, 0.0), truth).people.empty());
  EXPECT_TRUE(s.observe(0.2, Vec2(0.6, 0.0), truth).people.empty());  // of t = 0: CoM at 0
  EXPECT_TRUE(s.observe(0.3, Vec2(0.9, 0.0), truth).people.empty());  // of t = 0.1: 4.7 m
  EXPECT_EQ(s.observe(0.4, Vec2(1.2, 0.0), truth).people.size(), 1u);  // of t = 0.2: 4.4 m
}

// Occlusion by people: B exactly behind A is hidden, C beside is visible, A
// (in front) is visible; nothing is hidden without people occlusion.
TEST(Perception, PersonBehindAnotherIsHidden) {
  const std::vector<Person> truth = {person(1, 3.0, 0.0), person(2, 6.0, 0.0), person(3, 6.0, 2.5)};
  for (Occlusion o : {Occlusion::People, Occlusion::All}) {
    SensorModel m;
    m.occlusion = o;
    Sensor s = sensor_of(m);
    const SensedCrowd c = s.observe(0.0, Vec2::Zero(), truth);
    EXPECT_EQ(ids(c), (std::set<std::uint32_t>{1, 3})) << to_string(o);
    EXPECT_EQ(s.stats().occluded, 1u);
  }
  for (Occlusion o : {Occlusion::None, Occlusion::Walls}) {
    SensorModel m;
    m.occlusion = o;
    EXPECT_EQ(ids(sensor_of(m).observe(0.0, Vec2::Zero(), truth)), (std::set<std::uint32_t>{1, 2, 3}))
        << to_string(o);
  }
  // The sensor moved beside them: nobody in the way.
  SensorModel m;
  m.occlusion = Occlusion::People;
  EXPECT_EQ(ids(sensor_of(m).observe(0.0, Vec2(4.5, 5.0), truth)), (std::set<std::uint32_t>{1, 2, 3}));
}

// The angular rule: B at (6, 0.9) behind A at (3, 0) (both 0.5 m). Lines of
// sight from the origin to B + s r n (n perpendicular to the sight line):
// distance of A's centre to them, |3 y| / |(x, y)|: s = -1: 0.20, -0.5: 0.32,
// 0: 0.445 (blocked, < 0.5), 0.5: 0.57, 1: 0.69 (clear). Centre ray: hidden;
// five rays: 3/5 blocked, hidden at a fraction 0.5, visible at 0.7.
TEST(Perception, PartlyHiddenPersonFollowsTheFraction) {
  const std::vector<Person> truth = {person(1, 3.0, 0.0), person(2, 6.0, 0.9)};
  auto visible_b = [&](int rays, double fraction) {
    SensorModel m;
    m.occlusion = Occlusion::People;
    m.occlusion_rays = rays;
    m.occlusion_fraction = fraction;
    return ids(sensor_of(m).observe(0.0, Vec2::Zero(), truth)).count(2) == 1;
  };
  EXPECT_FALSE(visible_b(1, 1.0));
  EXPECT_FALSE(visible_b(5, 0.5));
  EXPECT_FALSE(visible_b(5, 0.6));
  EXPECT_TRUE(visible_b(5, 0.7));
  EXPECT_TRUE(visible_b(5, 1.0));
}

// Occlusion by a wall of the map (x in [2, 2.2], |y| <= 2): behind it hidden,
// in front of it or past its end visible; people occlusion alone ignores it.
TEST(Perception, PersonBehindAWallIsHidden) {
  const auto map = small_wall_map();
  const std::vector<Person> truth = {person(1, 5.0, 0.0), person(2, 5.0, 3.0), person(3, 1.0, -1.0),
                                     person(4, 3.0, 4.5)};  // person 3 is in nobody's way
  // Person 2: the line of sight crosses x = 2.1 at y = 1.26 (wall); person 4 at y = 3.15 (past its end).
  SensorModel walls;
  walls.occlusion = Occlusion::Walls;
  Sensor s = sensor_of(walls, 1, 0.0, 0.0, map);
  EXPECT_EQ(ids(s.observe(0.0, Vec2::Zero(), truth)), (std::set<std::uint32_t>{3, 4}));
  EXPECT_TRUE(s.wall_between(Vec2(0.0, 0.0), Vec2(4.0, 1.9)));
  EXPECT_TRUE(s.wall_between(Vec2(4.0, -1.9), Vec2(0.0, 0.0)));  // either direction
  EXPECT_FALSE(s.wall_between(Vec2(0.0, 0.0), Vec2(1.8, 1.0)));
  EXPECT_FALSE(s.wall_between(Vec2(0.0, 2.6), Vec2(4.0, 2.6)));   // beside the wall's end
  EXPECT_FALSE(s.wall_between(Vec2(0.0, -2.6), Vec2(4.0, -2.6)));
  EXPECT_TRUE(s.wall_between(Vec2(2.1, -5.0), Vec2(2.1, 5.0)));   // along it
  SensorModel people;
  people.occlusion = Occlusion::People;
  EXPECT_EQ(ids(sensor_of(people, 1, 0.0, 0.0, map).observe(0.0, Vec2::Zero(), truth)),
            (std::set<std::uint32_t>{1, 2, 3, 4}));
}

// Coverage, a hand-made case: a person standing at (3, 0) steps to (3.2, 0)
// at period 5; D_p = 0.1, D_v = 0, N = 2 (samples k, k+1, k+2). Pairs of
// observations 3 and 4 see the step at a checked sample (error 0.2 > 0.1):
// 8 of 10 pairs covered; samples: pairs 0-7 checked 3 times, 8 twice, 9 once
// (27), of which pair 3 fails 1 and pair 4 fails 2.
TEST(Perception, CoverageCountsAgainstTheDefinition) {
  Sensor s = sensor_of(SensorModel{}, 1, 0.1, 0.0, nullptr, 2);
  for (int k = 0; k < 10; ++k) s.observe(k * kTau, Vec2::Zero(), {person(1, k < 5 ? 3.0 : 3.2, 0.0)});
  const PerceptionStats st = s.stats();
  EXPECT_EQ(st.pairs, 10u);
  EXPECT_EQ(st.covered_pairs, 8u);
  EXPECT_EQ(st.samples, 27u);
  EXPECT_EQ(st.covered_samples, 24u);
  EXPECT_NEAR(st.max_error, 0.2, 1e-12);
  EXPECT_NEAR(*st.coverage(), 0.8, 1e-12);
}

// The radius grows by D_v per second from the stamp: a person walking at
// 0.5 m/s reported standing is covered by D_v = 0.5 (the error is 0.5 t) and
// not by D_v = 0.4 past sample 0; with latency, the age counts from the stamp.
TEST(Perception, CoverageGrowsWithDvAndTheObservationAge) {
  auto coverage = [](double dv, double latency) {
    SensorModel m;
    m.latency = latency;
    Sensor s = sensor_of(m, 1, 0.0, dv, nullptr, 5);
    for (int k = 0; k < 30; ++k) {
      Person p = person(1, 3.0 + 0.5 * k * kTau, 0.0);  // moves, velocity reported 0
      s.observe(k * kTau, Vec2::Zero(), {p});
    }
    return s.stats();
  };
  EXPECT_EQ(*coverage(0.5, 0.0).coverage(), 1.0);
  EXPECT_EQ(*coverage(0.5, 0.2).coverage(), 1.0);
  const PerceptionStats low = coverage(0.4, 0.0);
  // Each pair is covered at its sample 0 only; the last one (the run's end)
  // was checked at sample 0 only: 1 pair of 30.
  EXPECT_NEAR(*low.coverage(), 1.0 / 30.0, 1e-12);
  EXPECT_NEAR(*low.sample_coverage(), 30.0 / static_cast<double>(low.samples), 1e-12);
  // D_v = 0 and latency 0.2 s: the error at sample 0 is 0.5 (t - stamp) > 0
  // but for the first observation (of t = 0 at t = 0), at its sample 0.
  EXPECT_EQ(coverage(0.0, 0.2).covered_samples, 1u);
}

// A perfect sensor and a crowd at constant velocity: everything covered, even
// with D_p = D_v = 0.
TEST(Perception, PerfectSensorCoversEverything) {
  Sensor s = sensor_of(SensorModel{});
  std::vector<Person> truth = {person(1, 3.0, 1.0, -0.5, 0.1), person(2, 6.0, -1.0, -0.4, -0.2)};
  for (int k = 0; k < 40; ++k) {
    s.observe(k * kTau, Vec2::Zero(), truth);
    move_crowd(truth, kTau);
  }
  EXPECT_EQ(*s.stats().coverage(), 1.0);
  EXPECT_EQ(s.stats().pairs, 80u);
  EXPECT_LT(s.stats().max_error, 1e-9);
}

// The scenario keys: read, defaults kept, errors name the key.
TEST(Perception, ScenarioKeys) {
  const Scenario s = parse_scenario(
      "perception:\n  range: 6\n  position_noise: 0.05\n  velocity_noise: 0.1\n  miss_probability: 0.1\n"
      "  miss_periods: 3\n  latency: 0.2\n  occlusion: all\n  occlusion_rays: 5\n  occlusion_fraction: 0.6\n",
      "t.yaml");
  const SensorModel& m = s.perception.sensor;
  EXPECT_EQ(m.position_noise, 0.05);
  EXPECT_EQ(m.velocity_noise, 0.1);
  EXPECT_EQ(m.miss_probability, 0.1);
  EXPECT_EQ(m.miss_periods, 3);
  EXPECT_EQ(m.latency, 0.2);
  EXPECT_EQ(m.occlusion, Occlusion::All);
  EXPECT_EQ(m.occlusion_rays, 5);
  EXPECT_EQ(m.occlusion_fraction, 0.6);
  const SensorModel d = parse_scenario("perception:\n  range: 6\n", "t.yaml").perception.sensor;
  EXPECT_EQ(d.position_noise, 0.0);
  EXPECT_EQ(d.occlusion, Occlusion::None);
  EXPECT_EQ(d.miss_periods, 1);
  auto error_of = [](const std::string& yaml) {
    try {
      (void)parse_scenario(yaml, "t.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"perception:\n  position_noise: -0.1\n", "position_noise"},
           {"perception:\n  velocity_noise: 9\n", "velocity_noise"},
           {"perception:\n  miss_probability: 1.5\n", "miss_probability"},
           {"perception:\n  miss_periods: 0\n", "miss_periods"},
           {"perception:\n  latency: -1\n", "latency"},
           {"perception:\n  occlusion: walls_and_people\n", "occlusion"},
           {"perception:\n  occlusion_rays: 0\n", "occlusion_rays"},
           {"perception:\n  occlusion_fraction: 0\n", "occlusion_fraction"}}) {
    const std::string e = error_of(yaml);
    EXPECT_NE(e.find("t.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("'perception." + key + "'"), std::string::npos) << e;
  }
}

// The world sends the sensor's observations: with latency the crowd sent at
// period k is stamped (k - 2) tau and has the people of then.
TEST(Perception, WorldSendsTheSensorsObservations) {
  Scenario s = make_walk_scenario(Vec2(0.0, 0.0), 1.0);
  s.people = {person(1, 3.0, 0.0, -0.5, 0.0)};
  s.perception.sensor.latency = 0.2;
  ScriptedDriver driver;
  World world(s, planner::PlannerConfig{}, WorldOptions{});
  const RunResult r = world.run(driver);
  ASSERT_GE(driver.crowds.size(), 5u);
  for (std::size_t k = 0; k < driver.crowds.size(); ++k) {
    const double then = std::max(0.0, (static_cast<double>(k) - 2.0) * kTau);
    EXPECT_NEAR(driver.crowds[k].stamp, then, 1e-12);
    ASSERT_EQ(driver.crowds[k].people.size(), 1u);
    EXPECT_NEAR(driver.crowds[k].people[0].position.x(), 3.0 - 0.5 * then, 1e-12);
  }
  // Constant velocity and a perfect but late sensor: the planner's prediction
  // from the stamp is exact, so everything is covered (D_p = D_v = 0).
  EXPECT_EQ(*r.perception.coverage(), 1.0);
  EXPECT_EQ(r.perception.observations, driver.crowds.size());
}

// The shipped noisy scenario through the world (a standing robot): its
// sensor hides, misses, is late and noisy, and the coverage shows it.
TEST(Perception, NoisyCrowdScenarioRuns) {
  Scenario s = load_scenario(std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/noisy_crowd.yaml");
  s.duration = 3.0;
  ScriptedDriver driver;
  World world(s, planner::PlannerConfig{}, WorldOptions{});
  const RunResult r = world.run(driver);
  const PerceptionStats& st = r.perception;
  EXPECT_EQ(st.observations, driver.crowds.size());
  EXPECT_GT(st.occluded, 0u);
  EXPECT_GT(st.missed, 0u);
  EXPECT_LT(*st.coverage(), 1.0);
  EXPECT_GT(*st.coverage(), 0.5);  // D_p 0.15, D_v 0.1 against 0.05 m / 0.1 m/s
  EXPECT_NEAR(driver.crowds.back().stamp, driver.states.back().stamp - 0.1, 1e-9);  // latency 0.1 s
  // The observations carry the scenario's D_p, D_v.
  EXPECT_EQ(driver.crowds.back().position_uncertainty, 0.15);
  EXPECT_EQ(driver.crowds.back().velocity_uncertainty, 0.1);
}
