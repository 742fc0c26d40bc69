// safewalk::sim — perception as a sensor: what the world tells the planner
// about the people each control period, and how well the planner's
// uncertainty radius covers what it got wrong (docs/perception.md).
//
// One observation at period k (time t), in this order:
//   1. latency: the world of the period whose start is nearest t - latency
//      (the older of two as near; with a fixed tau, period k - L, L =
//      round(latency / tau); the first period's world while the run is
//      younger than that; periods may last different taus): the robot's
//      CoM and the people then; the observation is stamped with that time;
//   2. range: people whose body meets the circle of `range` around that CoM
//      (4.3);
//   3. occlusion: a person is hidden when at least `occlusion_fraction` of
//      `occlusion_rays` lines of sight are blocked. The rays go from the CoM
//      (the sensor) to points spread evenly across the person's disc, on the
//      diameter perpendicular to the line of sight (one ray: its centre). A
//      ray is blocked by another person's disc whose centre is closer to the
//      sensor and that the ray passes through (distance to the segment <
//      radius), or by a wall: an occupied cell of the map's footprint (the
//      obstacle voxels of the body band, obstacles::Footprint) crossed by
//      the segment. Every person blocks, observed or not;
//   4. missed detections: each period a person not already lost is lost with
//      probability miss_probability, for miss_periods periods (this one
//      included); 1 is an independent miss per period;
//   5. noise: N(0, position_noise^2) on each axis of the position,
//      N(0, velocity_noise^2) on each axis of the velocity, drawn anew every
//      period (white noise).
// The random draws come from their own stream (PortableRng seeded with
// derive_seed(seed, kPerceptionStream)), and every person of the world draws
// the same numbers every period whatever the settings (a uniform, then four
// normals), so that enabling noise does not change the crowd and enabling
// one effect does not change another's draws.
// With the defaults (no noise, no miss, no latency, no occlusion) the
// observation is exactly the people within range at time t.
#pragma once

#include "safewalk/obstacles/footprint.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/sim/crowd.hpp"

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace safewalk::sim {

/// Which bodies hide people from the sensor.
enum class Occlusion : std::uint8_t { None, People, Walls, All };
const char* to_string(Occlusion occlusion);               ///< "none", "people", "walls", "all"
/// From "none", "people", "walls", "all"; nullopt for anything else.
std::optional<Occlusion> occlusion_from(const std::string& name);

/// The sensor's imperfections. The defaults are a perfect sensor.
struct SensorModel {
  double position_noise = 0.0;    ///< m, standard deviation per axis
  double velocity_noise = 0.0;    ///< m/s, standard deviation per axis
  double miss_probability = 0.0;  ///< per person per period, in [0, 1]
  int miss_periods = 1;           ///< periods a missed person stays lost (>= 1)
  double latency = 0.0;           ///< s, rounded to whole control periods
  Occlusion occlusion = Occlusion::None;
  int occlusion_rays = 1;           ///< lines of sight per person (>= 1; 1: the centre only)
  double occlusion_fraction = 1.0;  ///< share of blocked rays that hides a person, in (0, 1]
};

/// The perception of a scenario (`perception:` keys, scenario.hpp).
struct PerceptionParams {
  double range = 10.0;                 ///< m
  double position_uncertainty = -1.0;  ///< D_p (m) in every observation; < 0: not given
  double velocity_uncertainty = -1.0;  ///< D_v (m/s); < 0: not given
  SensorModel sensor;
};

/// Plausible limits of the sensor model's parameters (scenario keys and
/// safewalk-eval flags are refused outside them).
constexpr double kMaxPerceptionNoise = 5.0;      ///< m and m/s: beyond it nothing is perceived
constexpr int kMaxMissPeriods = 1000;            ///< 100 s at tau = 0.1 s
constexpr double kMaxPerceptionLatency = 10.0;   ///< s: far past any crowd.max_age
constexpr int kMaxOcclusionRays = 101;           ///< more lines of sight add nothing measurable

/// "" when `model` is within its limits, else one phrase naming the field,
/// its range and the value (for scenario and command-line errors).
std::string sensor_model_error(const SensorModel& model);

/// Index of the perception's stream among the seeds derived from a run's seed.
constexpr std::uint64_t kPerceptionStream = 0x70657263657074ULL;  // "percept"

/// What the sensor did and how well the planner's radius covered its errors
/// over a run. A "pair" is one observed person in one observation; it is
/// checked at the planner's samples t + j tau, j = 0..N (N: horizon samples),
/// against the person's true position then: covered when
/// |true - (p_obs + v_obs (t_j - stamp))| <= D_p + D_v (t_j - stamp) at every
/// sample (the planner's grown radius, docs/planner.md, "Stale data").
/// The last observations of a run are checked over the samples it lasted.
struct PerceptionStats {
  std::uint64_t observations = 0;     ///< observations sent
  std::uint64_t reported = 0;         ///< people in them, summed over the observations
  std::uint64_t occluded = 0;         ///< people within range hidden (step 3), summed
  std::uint64_t missed = 0;           ///< people within range, not hidden, lost (step 4), summed
  std::uint64_t pairs = 0;            ///< observed (observation, person) pairs checked
  std::uint64_t covered_pairs = 0;    ///< ... within the radius at every checked sample
  std::uint64_t samples = 0;          ///< (pair, sample) checks
  std::uint64_t covered_samples = 0;  ///< ... within the radius
  double max_error = 0.0;             ///< m, largest |true - predicted| over the checks

  /// Adds another run's counts (max_error: the larger).
  void add(const PerceptionStats& other);
  /// covered_pairs / pairs; nullopt without pairs.
  std::optional<double> coverage() const;
  /// covered_samples / samples; nullopt without samples.
  std::optional<double> sample_coverage() const;
};

/// One observation: its stamp and the people it reports.
struct SensedCrowd {
  double stamp = 0.0;
  std::vector<Person> people;
};

/// The sensor of one run, fed the true world every period.
class Sensor {
 public:
  /// `seed`: the run's seed; `default_radius`:
  /// the body radius of people without one; `map`: the walls (may be null:
  /// nothing to hide behind); `dp`, `dv`: the D_p, D_v the planner uses for
  /// these observations; `horizon_samples`: N.
  Sensor(const PerceptionParams& params, std::uint64_t seed, double default_radius,
         std::shared_ptr<const obstacles::ObstacleMap> map, double dp, double dv, int horizon_samples);

  /// The observation of the period starting at t, given the robot's CoM and
  /// everybody now; also checks the pending pairs against `people`.
  SensedCrowd observe(double t, const Vec2& com, const std::vector<Person>& people);

  /// True when the segment from `from` to `to` crosses an occupied cell of
  /// the map's footprint (false without a map).
  bool wall_between(const Vec2& from, const Vec2& to) const;

  /// The figures so far, the pairs still pending counted over the samples
  /// checked (the run's end).
  PerceptionStats stats() const;

 private:
  struct Snapshot {
    double t = 0.0;
    Vec2 com = Vec2::Zero();
    std::vector<Person> people;
  };
  struct Pending {
    std::uint32_t id = 0;
    Vec2 position = Vec2::Zero();
    Vec2 velocity = Vec2::Zero();
    double stamp = 0.0;
    int samples_left = 0;  ///< checks still due (the first at the observation's period)
    bool covered = true;
  };

  bool hidden(const Person& target, const Vec2& sensor, const std::vector<Person>& people) const;
  bool ray_blocked(const Vec2& sensor, const Vec2& point, const Person& target,
                   const std::vector<Person>& people) const;
  void check_pending(double t, const std::vector<Person>& people);
  void finish_pair(const Pending& p);

  PerceptionParams params_;
  double default_radius_;
  double dp_, dv_;
  int horizon_samples_;
  PortableRng rng_;
  std::optional<obstacles::Footprint> walls_;
  std::deque<Snapshot> history_;            ///< the periods from the one nearest t - latency
  std::map<std::uint32_t, int> lost_for_;   ///< person id -> periods still lost
  std::vector<Pending> pending_;
  PerceptionStats stats_;
};

/// People whose body (radius, default_radius when not positive) meets the
/// circle of radius `range` around `com` (4.3).
std::vector<Person> perceive(const std::vector<Person>& people, const Vec2& com, double range,
                             double default_radius);

}  // namespace safewalk::sim
