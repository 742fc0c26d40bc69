// The crowd generator: portable randomness, determinism, statistics (8.2).
#include "safewalk/sim/crowd.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace safewalk::sim;

TEST(PortableRng, EngineIsTheStandardOne) {
  // [rand.predef]: the 10000th draw of a default-constructed mt19937_64.
  std::mt19937_64 engine;
  for (int i = 1; i < 10000; ++i) engine();
  EXPECT_EQ(engine(), 9981545732273789042ULL);
  // uniform01 is the top 53 bits of one draw.
  std::mt19937_64 reference(42);
  PortableRng rng(42);
  EXPECT_EQ(rng.uniform01(), static_cast<double>(reference() >> 11) * 0x1.0p-53);
}

TEST(PortableRng, NormalMoments) {
  PortableRng rng(7);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.normal(1.0, 2.0);
    sum += z;
    sum2 += z * z;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 1.0, 4 * 2.0 / std::sqrt(n));              // 4 standard errors
  EXPECT_NEAR(std::sqrt(var), 2.0, 4 * 2.0 / std::sqrt(2.0 * n));
}

TEST(CrowdGenerator, SameSeedSameCrowdDifferentSeedsDiffer) {
  CrowdGeneratorParams p;
  p.seed = 11;
  const auto a = generate_crowd(p), b = generate_crowd(p);
  ASSERT_EQ(a.size(), 16u);
  for (std::size_t j = 0; j < a.size(); ++j) {
    EXPECT_EQ(a[j].position, b[j].position);
    EXPECT_EQ(a[j].velocity, b[j].velocity);
    EXPECT_EQ(a[j].id, j + 1);
  }
  p.seed = 12;
  const auto c = generate_crowd(p);
  int same = 0;
  for (std::size_t j = 0; j < a.size(); ++j) same += a[j].position == c[j].position;
  EXPECT_EQ(same, 0);
}

TEST(CrowdGenerator, GoldenValuesDoNotDrift) {
  // Values of this implementation (Box-Muller over mt19937_64) for seed 1; any
  // change of the draw order or of the transforms changes stored evaluations.
  CrowdGeneratorParams p;
  p.seed = 1;
  p.persons = 2;
  const auto crowd = generate_crowd(p);
  PortableRng rng(1);  // the documented order: x, y, then v_y
  const double x = rng.uniform(2.0, 12.0), y = rng.uniform(-4.0, 4.0), vy = rng.normal(0.0, 0.2);
  EXPECT_EQ(crowd[0].position.x(), x);
  EXPECT_EQ(crowd[0].position.y(), y);
  EXPECT_EQ(crowd[0].velocity.y(), vy);
  EXPECT_EQ(crowd[0].velocity.x(), -0.5);
}

TEST(CrowdGenerator, Statistics) {  // uniform over 10 x 8 m, v = (-V, N(0, 0.2^2))
  CrowdGeneratorParams p;
  p.persons = 50000;
  p.speed = 1.5;
  p.seed = 99;
  const auto crowd = generate_crowd(p);
  const double n = static_cast<double>(crowd.size());
  double sx = 0, sy = 0, svy = 0, svy2 = 0;
  for (const auto& q : crowd) {
    EXPECT_EQ(q.velocity.x(), -1.5);
    ASSERT_GE(q.position.x(), 2.0);
    ASSERT_LT(q.position.x(), 12.0);
    ASSERT_GE(q.position.y(), -4.0);
    ASSERT_LT(q.position.y(), 4.0);
    sx += q.position.x();
    sy += q.position.y();
    svy += q.velocity.y();
    svy2 += q.velocity.y() * q.velocity.y();
  }
  const double mean_vy = svy / n, std_vy = std::sqrt(svy2 / n - mean_vy * mean_vy);
  EXPECT_NEAR(sx / n, 7.0, 4 * (10 / std::sqrt(12.0)) / std::sqrt(n));
  EXPECT_NEAR(sy / n, 0.0, 4 * (8 / std::sqrt(12.0)) / std::sqrt(n));
  EXPECT_NEAR(mean_vy, 0.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(std_vy, 0.2, 4 * 0.2 / std::sqrt(2 * n));
}

TEST(CrowdGenerator, NobodyStartsOnTheRobot) {
  CrowdGeneratorParams p;
  p.area = {-2.0, -2.0, 2.0, 2.0};  // around the robot
  p.persons = 2000;
  for (const auto& q : generate_crowd(p)) ASSERT_GE(q.position.norm(), 1.0);
}

TEST(CrowdGenerator, BadParametersThrow) {
  CrowdGeneratorParams p;
  p.persons = -1;
  EXPECT_THROW(generate_crowd(p), std::invalid_argument);
  p = {};
  p.area = {2, 4, 1, 5};
  EXPECT_THROW(generate_crowd(p), std::invalid_argument);
  p = {};
  p.area = {-0.1, -0.1, 0.1, 0.1};  // entirely on the robot
  EXPECT_THROW(generate_crowd(p), std::invalid_argument);
}

TEST(CrowdGenerator, DerivedSeedsAreDeterministicAndDistinct) {
  EXPECT_EQ(derive_seed(1, 5), derive_seed(1, 5));
  EXPECT_NE(derive_seed(1, 5), derive_seed(1, 6));
  EXPECT_NE(derive_seed(1, 5), derive_seed(2, 5));
}
