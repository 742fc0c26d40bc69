#include "safewalk/sim/crowd.hpp"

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

std::vector<Person> generate_crowd(const CrowdGeneratorParams& p, std::uint32_t first_id) {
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
  constexpr int kMaxRedraws = 1000;
  const double keep_out = p.robot_radius + p.radius;
  PortableRng rng(p.seed);
  std::vector<Person> people;
  people.reserve(static_cast<std::size_t>(p.persons));
  for (int j = 0; j < p.persons; ++j) {
    Person person;
    person.id = first_id + static_cast<std::uint32_t>(j);
    person.radius = p.radius;
    int draws = 0;
    do {
      if (++draws > kMaxRedraws)
        throw std::invalid_argument(
            "crowd generator: no position of the area is clear of the robot");
      // Separate statements: the evaluation order of function arguments is
      // unspecified, and the draws must come in the documented order.
      const double x = rng.uniform(a[0], a[2]);
      const double y = rng.uniform(a[1], a[3]);
      person.position = Vec2(x, y);
    } while ((person.position - p.robot_position).norm() < keep_out);
    person.velocity = Vec2(-p.speed, rng.normal(0.0, p.lateral_std));
    people.push_back(person);
  }
  return people;
}

void move_crowd(std::vector<Person>& people, double dt) {
  for (auto& person : people) person.position += person.velocity * dt;  // (4.7) with m_ddot = 0
}

}  // namespace safewalk::sim
