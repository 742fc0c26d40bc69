#include "safewalk/sim/crowd.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace safewalk::sim {

double PortableRng::uniform01() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double PortableRng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

double PortableRng::normal(double mean, double stddev) {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double u1 = 1.0 - uniform01();  // (0, 1]: log is finite
  const double u2 = uniform01();
  return mean + stddev * std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

std::uint64_t derive_seed(std::uint64_t base, std::uint64_t index) {
  // splitmix64 applied twice: once to the base, once to the mix with the index.
  auto splitmix = [](std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  return splitmix(splitmix(base) ^ (index * 0xD1B54A32D192ED03ULL + 1));
}

namespace {

void check_mix(const CrowdMixParams& m) {
  if (m.group_size_weights.empty())
    throw std::invalid_argument("crowd generator: group_size_weights must not be empty");
  double total = 0.0;
  for (double w : m.group_size_weights) {
    if (!(w >= 0.0) || !std::isfinite(w))
      throw std::invalid_argument("crowd generator: group_size_weights must be finite and >= 0");
    total += w;
  }
  if (!(total > 0.0)) throw std::invalid_argument("crowd generator: group_size_weights are all zero");
  if (!(m.group_spacing > 0.0))
    throw std::invalid_argument("crowd generator: group_spacing must be > 0, got " +
                                std::to_string(m.group_spacing));
  if (!(m.standing_fraction >= 0.0 && m.standing_fraction <= 1.0))
    throw std::invalid_argument("crowd generator: standing_fraction must be in [0, 1], got " +
                                std::to_string(m.standing_fraction));
}

// The size of the next unit: u in [0, 1) against the cumulated weights.
int unit_size(const std::vector<double>& weights, double u) {
  double total = 0.0;
  for (double w : weights) total += w;
  double cumulated = 0.0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    cumulated += weights[k];
    if (u * total < cumulated) return static_cast<int>(k) + 1;
  }
  return static_cast<int>(weights.size());  // u * total rounded up to the total
}

}  // namespace

std::vector<Person> generate_crowd(const CrowdGeneratorParams& p, std::uint32_t first_id,
                                   std::vector<std::uint32_t>* groups, std::uint32_t first_group) {
  const auto& a = p.area;
  if (p.persons < 0)
    throw std::invalid_argument("crowd generator: persons must be >= 0, got " +
                                std::to_string(p.persons));
  if (!(a[2] > a[0]) || !(a[3] > a[1]))
    throw std::invalid_argument("crowd generator: empty area [xmin, ymin, xmax, ymax]");
  if (!(p.lateral_std >= 0.0))
    throw std::invalid_argument("crowd generator: lateral_std must be >= 0, got " +
                                std::to_string(p.lateral_std));
  if (!(p.radius > 0.0))
    throw std::invalid_argument("crowd generator: radius must be > 0, got " +
                                std::to_string(p.radius));
  check_mix(p.mix);
  constexpr int kMaxRedraws = 1000;
  const double keep_out = p.robot_radius + p.radius;
  const bool draw_sizes = p.mix.group_size_weights.size() > 1;
  const bool draw_standing = p.mix.standing_fraction > 0.0;
  PortableRng rng(p.seed);
  std::vector<Person> people;
  people.reserve(static_cast<std::size_t>(p.persons));
  if (groups) groups->clear();
  std::uint32_t next_group = first_group;
  while (static_cast<int>(people.size()) < p.persons) {
    const int left = p.persons - static_cast<int>(people.size());
    const int size = std::min(left, draw_sizes ? unit_size(p.mix.group_size_weights, rng.uniform01()) : 1);
    const bool standing = draw_standing && rng.uniform01() < p.mix.standing_fraction;
    // Offsets of the members along the lateral direction, centred on the unit.
    auto offset = [&](int k) { return (k - 0.5 * (size - 1)) * p.mix.group_spacing; };
    Vec2 centre;
    Vec2 lateral(0.0, 1.0);  // of a unit of one, only the centre matters
    Vec2 velocity;
    int draws = 0;
    bool clear = false;
    do {
      if (++draws > kMaxRedraws)
        throw std::invalid_argument(
            "crowd generator: no position of the area is clear of the robot");
      // Separate statements: the evaluation order of function arguments is
      // unspecified, and the draws must come in the documented order.
      const double x = rng.uniform(a[0], a[2]);
      const double y = rng.uniform(a[1], a[3]);
      centre = Vec2(x, y);
      if (size == 1) {
        clear = (centre - p.robot_position).norm() >= keep_out;
        continue;
      }
      // A group's velocity is drawn with its position: its members' positions depend on it.
      velocity = Vec2(-p.speed, rng.normal(0.0, p.lateral_std));
      if (standing) velocity = Vec2::Zero();
      lateral = velocity.norm() > 0.0 ? Vec2(-velocity.y(), velocity.x()).normalized() : Vec2(0.0, 1.0);
      clear = true;
      for (int k = 0; k < size; ++k)
        if ((centre + offset(k) * lateral - p.robot_position).norm() < keep_out) clear = false;
    } while (!clear);
    if (size == 1) {
      velocity = Vec2(-p.speed, rng.normal(0.0, p.lateral_std));
      if (standing) velocity = Vec2::Zero();
    }
    const std::uint32_t group = size > 1 ? next_group++ : 0;
    for (int k = 0; k < size; ++k) {
      Person person;
      person.id = first_id + static_cast<std::uint32_t>(people.size());
      person.radius = p.radius;
      person.position = centre + offset(k) * lateral;
      person.velocity = velocity;
      people.push_back(person);
      if (groups) groups->push_back(group);
    }
  }
  return people;
}

void move_crowd(std::vector<Person>& people, double dt) {
  for (auto& person : people) person.position += person.velocity * dt;  // (4.7) with m_ddot = 0
}

}  // namespace safewalk::sim
