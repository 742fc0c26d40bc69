// safewalk::sim — the inattentive crowd (assumption 6) and its generator
// (section 8.2), with random numbers that are the same on every platform.
#pragma once

#include "safewalk/planner/types.hpp"

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace safewalk::sim {

using planner::Person;
using planner::Vec2;

/// Seeded random numbers whose values depend only on the seed: the engine is
/// std::mt19937_64 (fully specified by the standard) and the distributions are
/// written here (std::uniform_real_distribution / std::normal_distribution
/// differ between standard libraries).
class PortableRng {
 public:
  explicit PortableRng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1): the top 53 bits of one engine draw.
  double uniform01();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi);
  /// Normal N(mean, stddev^2) by the Box-Muller transform; every call uses two
  /// engine draws (the sine branch is not cached, so calls are independent of
  /// each other's parity).
  double normal(double mean, double stddev);

 private:
  std::mt19937_64 engine_;
};

/// Seed of item `index` of a series started from `base` (splitmix64 of both):
/// deterministic, and neighbouring indices give unrelated seeds.
std::uint64_t derive_seed(std::uint64_t base, std::uint64_t index);

/// The crowd of section 8.2: M people at positions uniform over `area`,
/// walking at velocity (-speed, N(0, lateral_std^2)).
struct CrowdGeneratorParams {
  int persons = 16;                 ///< M
  double speed = 0.5;               ///< V: the crowd walks along -x at V (m/s)
  /// [xmin, ymin, xmax, ymax] in the world frame (m). The default is the
  /// 10 x 8 m area ahead of a robot starting at the origin: x in [2, 12],
  /// y in [-4, 4] (the scenario loader shifts it to the robot's start).
  std::array<double, 4> area{2.0, -4.0, 12.0, 4.0};
  double lateral_std = 0.2;         ///< standard deviation of the speeds along y (m/s)
  double radius = 0.5;              ///< D_person of every generated person (m)
  std::uint64_t seed = 1;
  /// Positions overlapping this disc at the start (robot CoM, D_robot) are
  /// drawn again, so that nobody starts in collision.
  Vec2 robot_position = Vec2::Zero();
  double robot_radius = 0.5;
};

/// Draws the crowd. Per person, in this order: x, y (uniform), then v_y
/// (normal); a position overlapping the robot is redrawn (x, y again).
/// Ids are first_id, first_id + 1, ...
/// Throws std::invalid_argument on a bad parameter (persons < 0, empty area,
/// negative std, an area entirely overlapping the robot).
std::vector<Person> generate_crowd(const CrowdGeneratorParams& params, std::uint32_t first_id = 1);

/// Moves every person at constant velocity for dt seconds (assumption 6, 4.9).
void move_crowd(std::vector<Person>& people, double dt);

}  // namespace safewalk::sim
