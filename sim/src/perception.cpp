#include "safewalk/sim/perception.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace safewalk::sim {

namespace {

constexpr double kTimeEpsilon = 1e-9;      // s: two period starts this close are as near t - latency
constexpr double kCoverageTolerance = 1e-9;  // m: rounding of p + v t against the integrated crowd
constexpr double kFractionEpsilon = 1e-12;   // share of rays: k of n blocked against the threshold

constexpr struct {
  Occlusion value;
  const char* name;
} kOcclusionNames[] = {
    {Occlusion::None, "none"}, {Occlusion::People, "people"}, {Occlusion::Walls, "walls"}, {Occlusion::All, "all"}};

bool by_people(Occlusion o) { return o == Occlusion::People || o == Occlusion::All; }
bool by_walls(Occlusion o) { return o == Occlusion::Walls || o == Occlusion::All; }

// Distance from c to the segment [a, b].
double segment_distance(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - c).norm();
}

std::string out_of(const char* field, const char* range, double value) {
  char text[160];
  std::snprintf(text, sizeof text, "%s: expected %s, got %g", field, range, value);
  return text;
}

}  // namespace

const char* to_string(Occlusion occlusion) {
  for (const auto& n : kOcclusionNames)
    if (n.value == occlusion) return n.name;
  return "unknown";
}

std::optional<Occlusion> occlusion_from(const std::string& name) {
  for (const auto& n : kOcclusionNames)
    if (name == n.name) return n.value;
  return std::nullopt;
}

std::string sensor_model_error(const SensorModel& m) {
  auto bad = [](double v, double lo, double hi) { return !(v >= lo && v <= hi); };
  if (bad(m.position_noise, 0.0, kMaxPerceptionNoise)) return out_of("position_noise", "[0, 5] m", m.position_noise);
  if (bad(m.velocity_noise, 0.0, kMaxPerceptionNoise))
    return out_of("velocity_noise", "[0, 5] m/s", m.velocity_noise);
  if (bad(m.miss_probability, 0.0, 1.0)) return out_of("miss_probability", "[0, 1]", m.miss_probability);
  if (m.miss_periods < 1 || m.miss_periods > kMaxMissPeriods)
    return out_of("miss_periods", "an integer in [1, 1000]", m.miss_periods);
  if (bad(m.latency, 0.0, kMaxPerceptionLatency)) return out_of("latency", "[0, 10] s", m.latency);
  if (m.occlusion_rays < 1 || m.occlusion_rays > kMaxOcclusionRays)
    return out_of("occlusion_rays", "an integer in [1, 101]", m.occlusion_rays);
  if (!(m.occlusion_fraction > 0.0 && m.occlusion_fraction <= 1.0))
    return out_of("occlusion_fraction", "(0, 1]", m.occlusion_fraction);
  return "";
}

void PerceptionStats::add(const PerceptionStats& o) {
  observations += o.observations;
  reported += o.reported;
  occluded += o.occluded;
  missed += o.missed;
  pairs += o.pairs;
  covered_pairs += o.covered_pairs;
  samples += o.samples;
  covered_samples += o.covered_samples;
  max_error = std::max(max_error, o.max_error);
}

std::optional<double> PerceptionStats::coverage() const {
  if (pairs == 0) return std::nullopt;
  return static_cast<double>(covered_pairs) / static_cast<double>(pairs);
}

std::optional<double> PerceptionStats::sample_coverage() const {
  if (samples == 0) return std::nullopt;
  return static_cast<double>(covered_samples) / static_cast<double>(samples);
}

std::vector<Person> perceive(const std::vector<Person>& people, const Vec2& com, double range,
                             double default_radius) {
  std::vector<Person> seen;
  for (const auto& p : people) {
    const double radius = p.radius > 0.0 ? p.radius : default_radius;
    if ((p.position - com).norm() <= range + radius) seen.push_back(p);  // (4.3)
  }
  return seen;
}

Sensor::Sensor(const PerceptionParams& params, std::uint64_t seed, double default_radius,
               std::shared_ptr<const obstacles::ObstacleMap> map, double dp, double dv, int horizon_samples)
    : params_(params),
      default_radius_(default_radius),
      dp_(dp),
      dv_(dv),
      horizon_samples_(horizon_samples),
      rng_(derive_seed(seed, kPerceptionStream)) {
  if (map && by_walls(params_.sensor.occlusion)) walls_ = obstacles::obstacle_footprint(*map);
}

bool Sensor::wall_between(const Vec2& from, const Vec2& to) const {
  if (!walls_) return false;
  // Grid traversal (Amanatides and Woo): every cell the segment crosses, in order.
  const obstacles::Footprint& f = *walls_;
  const double res = f.resolution;
  auto cell = [&](double v, double origin) { return static_cast<long>(std::floor((v - origin) / res)); };
  long i = cell(from.x(), f.origin.x()), j = cell(from.y(), f.origin.y());
  const long i_end = cell(to.x(), f.origin.x()), j_end = cell(to.y(), f.origin.y());
  const Vec2 d = to - from;
  const int step_i = d.x() > 0.0 ? 1 : -1, step_j = d.y() > 0.0 ? 1 : -1;
  constexpr double kNever = std::numeric_limits<double>::infinity();
  auto first_crossing = [&](double start, double origin, long c, double delta, int step) {
    if (delta == 0.0) return kNever;
    const double boundary = origin + static_cast<double>(c + (step > 0 ? 1 : 0)) * res;
    return (boundary - start) / delta;
  };
  double t_i = first_crossing(from.x(), f.origin.x(), i, d.x(), step_i);
  double t_j = first_crossing(from.y(), f.origin.y(), j, d.y(), step_j);
  const double dt_i = d.x() != 0.0 ? res / std::abs(d.x()) : kNever;
  const double dt_j = d.y() != 0.0 ? res / std::abs(d.y()) : kNever;
  const long max_steps = std::abs(i_end - i) + std::abs(j_end - j);
  for (long n = 0;; ++n) {
    if (i >= 0 && j >= 0 && i < f.width && j < f.height && f.occupied_at(static_cast<int>(i), static_cast<int>(j)))
      return true;
    if ((i == i_end && j == j_end) || n >= max_steps) return false;
    if (t_i < t_j) {
      i += step_i;
      t_i += dt_i;
    } else {
      j += step_j;
      t_j += dt_j;
    }
  }
}

bool Sensor::ray_blocked(const Vec2& sensor, const Vec2& point, const Person& target,
                         const std::vector<Person>& people) const {
  if (by_people(params_.sensor.occlusion)) {
    const double target_distance = (target.position - sensor).norm();
    for (const auto& other : people) {
      if (other.id == target.id) continue;
      const double r = other.radius > 0.0 ? other.radius : default_radius_;
      if ((other.position - sensor).norm() < target_distance && segment_distance(sensor, point, other.position) < r)
        return true;
    }
  }
  return by_walls(params_.sensor.occlusion) && wall_between(sensor, point);
}

bool Sensor::hidden(const Person& target, const Vec2& sensor, const std::vector<Person>& people) const {
  const SensorModel& m = params_.sensor;
  if (m.occlusion == Occlusion::None) return false;
  const Vec2 sight = target.position - sensor;
  const double distance = sight.norm();
  const Vec2 across = distance > 0.0 ? Vec2(-sight.y() / distance, sight.x() / distance) : Vec2(0.0, 1.0);
  const double r = target.radius > 0.0 ? target.radius : default_radius_;
  int blocked = 0;
  for (int k = 0; k < m.occlusion_rays; ++k) {
    // Evenly across the diameter perpendicular to the line of sight: s in [-1, 1].
    const double s = m.occlusion_rays == 1 ? 0.0 : -1.0 + 2.0 * k / (m.occlusion_rays - 1);
    if (ray_blocked(sensor, target.position + s * r * across, target, people)) ++blocked;
  }
  return static_cast<double>(blocked) >= m.occlusion_fraction * m.occlusion_rays - kFractionEpsilon;
}

SensedCrowd Sensor::observe(double t, const Vec2& com, const std::vector<Person>& people) {
  history_.push_back({t, com, people});
  // The period whose start is nearest t - latency (the older on a tie), or
  // the first one; the periods before it are never needed again.
  const double then_t = t - params_.sensor.latency;
  while (history_.size() > 1 &&
         std::abs(history_[1].t - then_t) < std::abs(history_[0].t - then_t) - kTimeEpsilon)
    history_.pop_front();
  const Snapshot& then = history_.front();
  const SensorModel& m = params_.sensor;

  SensedCrowd out;
  out.stamp = then.t;
  const double range = params_.range;
  for (const auto& truth : then.people) {
    // The same draws for everybody every period, whatever the settings.
    const double u_miss = rng_.uniform01();
    const Vec2 dpos(rng_.normal(0.0, 1.0), rng_.normal(0.0, 1.0));
    const Vec2 dvel(rng_.normal(0.0, 1.0), rng_.normal(0.0, 1.0));
    int& lost = lost_for_[truth.id];
    if (lost == 0 && m.miss_probability > 0.0 && u_miss < m.miss_probability) lost = m.miss_periods;
    const bool lost_now = lost > 0;
    if (lost > 0) --lost;

    const double radius = truth.radius > 0.0 ? truth.radius : default_radius_;
    if (!((truth.position - then.com).norm() <= range + radius)) continue;  // (4.3), as perceive()
    if (hidden(truth, then.com, then.people)) {
      ++stats_.occluded;
      continue;
    }
    if (lost_now) {
      ++stats_.missed;
      continue;
    }
    Person seen = truth;
    if (m.position_noise > 0.0) seen.position += m.position_noise * dpos;
    if (m.velocity_noise > 0.0) seen.velocity += m.velocity_noise * dvel;
    out.people.push_back(seen);
  }
  ++stats_.observations;
  stats_.reported += out.people.size();
  for (const auto& p : out.people) pending_.push_back({p.id, p.position, p.velocity, out.stamp, horizon_samples_ + 1, true});
  check_pending(t, people);
  return out;
}

void Sensor::check_pending(double t, const std::vector<Person>& people) {
  std::vector<Pending> still;
  for (Pending& p : pending_) {
    const auto truth = std::find_if(people.begin(), people.end(), [&](const Person& q) { return q.id == p.id; });
    if (truth != people.end()) {
      const double age = t - p.stamp;
      const double error = (truth->position - (p.position + age * p.velocity)).norm();
      const bool inside = error <= dp_ + dv_ * age + kCoverageTolerance;
      stats_.max_error = std::max(stats_.max_error, error);
      ++stats_.samples;
      if (inside) ++stats_.covered_samples;
      p.covered = p.covered && inside;
    }
    if (--p.samples_left > 0)
      still.push_back(p);
    else
      finish_pair(p);
  }
  pending_ = std::move(still);
}

void Sensor::finish_pair(const Pending& p) {
  ++stats_.pairs;
  if (p.covered) ++stats_.covered_pairs;
}

PerceptionStats Sensor::stats() const {
  PerceptionStats s = stats_;
  for (const Pending& p : pending_) {
    ++s.pairs;
    if (p.covered) ++s.covered_pairs;
  }
  return s;
}

}  // namespace safewalk::sim
