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

/// Groups walking side by side and standing people in a generated crowd
/// (docs/crowds.md). The defaults (everybody alone and walking) draw exactly
/// the crowd of section 8.2.
struct CrowdMixParams {
  /// Relative weights of walking units of 1, 2, 3, ... people; [1]: everybody
  /// alone. A unit's size is drawn only when there are two weights or more.
  std::vector<double> group_size_weights{1.0};
  /// m between the centres of neighbours of a group, side by side
  /// (perpendicular to their velocity).
  double group_spacing = 1.2;
  /// Share of the units that stand (zero velocity, their desired velocity
  /// too); drawn per unit only when > 0.
  double standing_fraction = 0.0;
};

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
  CrowdMixParams mix;               ///< groups and standing people
};

/// Draws the crowd, unit by unit (a unit is one person or a group). Per unit,
/// in this order: its size (uniform01 against the cumulated weights; only
/// with two weights or more), whether it stands (uniform01 < standing_fraction;
/// only when standing_fraction > 0), x, y (uniform: the unit's centre), then
/// v_y (normal; zeroed for a standing unit; for a group of two or more, v_y
/// is drawn after every x, y: the members' places depend on it). The members of a unit of n stand
/// side by side at (k - (n - 1) / 2) group_spacing, k = 0 .. n-1, along the
/// left normal of their velocity (along +y when it is zero), and share it; a
/// unit with a member overlapping the robot is redrawn (x, y again). The last
/// unit is cut to the people left. Ids are first_id, first_id + 1, ...
/// `groups` (optional) receives one entry per person: 0 for a person alone,
/// else the unit's group number, first_group, first_group + 1, ...
/// Throws std::invalid_argument on a bad parameter (persons < 0, empty area,
/// negative std, an area entirely overlapping the robot, group weights empty,
/// negative or all zero, spacing <= 0, standing_fraction outside [0, 1]).
std::vector<Person> generate_crowd(const CrowdGeneratorParams& params, std::uint32_t first_id = 1,
                                   std::vector<std::uint32_t>* groups = nullptr,
                                   std::uint32_t first_group = 1);

/// Moves every person at constant velocity for dt seconds (assumption 6, 4.9).
void move_crowd(std::vector<Person>& people, double dt);

}  // namespace safewalk::sim
