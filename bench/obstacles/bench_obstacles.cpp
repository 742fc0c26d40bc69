// safewalk-bench-obstacles: the obstacle work of one control period on the
// hall map (30 x 20 m at 0.05 m): halfspaces + verify for an 18-sample CoM
// path, against the naive version (one full FCL distance query per sample,
// against the whole fcl::OcTree, fresh result, no reuse).
//
//   safewalk-bench-obstacles [--map <path or name>] [benchmark flags]
//
// Ends with the line  obstacles: <median> ms vs naive <median> ms: <ratio>x
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <vector>

using namespace safewalk::obstacles;

namespace {

constexpr int kSamples = 18;  // horizon N = 1.8 s / 0.1 s

struct Fixture {
  std::shared_ptr<const ObstacleMap> map;
  std::vector<std::vector<Eigen::Vector2d>> paths;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// A predicted CoM path: 18 samples at 0.1 s walking at 0.45 m/s in direction
// `heading`, with the lateral sway of the steps (0.04 m, 0.8 s period).
std::vector<Eigen::Vector2d> walking_path(Eigen::Vector2d start, double heading) {
  std::vector<Eigen::Vector2d> p;
  const Eigen::Vector2d u(std::cos(heading), std::sin(heading)), v(-u.y(), u.x());
  for (int k = 0; k < kSamples; ++k) p.push_back(start + 0.045 * k * u + 0.04 * std::sin(2 * M_PI * k / 8.0) * v);
  return p;
}

void make_paths(Fixture& f) {
  // open floor, passing pillars closely, along and towards walls, at the
  // central column, in a corner: the places where the work differs.
  const struct {
    double x, y, heading;
  } starts[] = {
      {2.0, 0.0, 0.0},       // open floor, 1.5 m from the west wall
      {5.6, 3.05, 0.0},      // passing the pillar (6, 4) at ~0.1 m clearance
      {11.6, -3.0, 0.0},     // passing the pillar (12, -4)
      {20.0, 9.3, 0.0},      // along the north wall
      {0.7, -3.0, 1.5708},   // along the west wall, heading +y
      {28.6, 0.0, 0.0},      // walking up to the east wall
      {28.8, 8.6, 0.785},    // into the north-east corner
      {14.0, -1.0, 0.0},     // below the central column
      {17.0, 0.0, 0.0},      // leaving the central column behind
      {23.0, -3.0, 0.3},     // diagonally past the pillar (24, -4)
      {8.0, 0.0, 1.5708},    // open floor, nothing within range
      {11.2, 4.95, 0.0},     // above the pillar (12, 4)
  };
  for (const auto& s : starts) f.paths.push_back(walking_path(Eigen::Vector2d(s.x, s.y), s.heading));
}

// One period, our way: the halfspaces of the 18 samples, then the FCL check.
double period(ObstacleQuery& q, const std::vector<Eigen::Vector2d>& pts, Halfspace* h) {
  q.halfspaces(pts.data(), kSamples, h);
  const Clearance c = q.verify(pts.data(), kSamples);
  return c.clearance + h[0].offset;
}

// One period, naively: a full FCL distance per sample (gives the nearest
// point, hence the halfspace, and the clearance).
double naive_period(ObstacleQuery& q, const std::vector<Eigen::Vector2d>& pts) {
  double worst = kNoObstacleClearance;
  Eigen::Vector3d nearest;
  for (const auto& p : pts) worst = std::min(worst, q.fcl_distance(p, &nearest) + 0.0 * nearest.x());
  return worst;
}

QuerySettings with(FclCheck mode) {
  QuerySettings s;
  s.fcl_check = mode;
  return s;
}

void BM_ObstaclePeriod(benchmark::State& state, FclCheck mode) {
  ObstacleQuery q(fixture().map, with(mode));
  Halfspace h[kSamples];
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(period(q, fixture().paths[i++ % fixture().paths.size()], h));
}

void BM_ObstaclePeriodPerPath(benchmark::State& state) {
  ObstacleQuery q(fixture().map);
  Halfspace h[kSamples];
  const auto& pts = fixture().paths[static_cast<std::size_t>(state.range(0))];
  for (auto _ : state) benchmark::DoNotOptimize(period(q, pts, h));
  const Clearance c = q.verify(pts.data(), kSamples);
  state.counters["clearance_m"] = c.clearance;
  state.counters["fcl_queries"] = c.fcl_queries;
}

void BM_HalfspacesOnly(benchmark::State& state) {
  ObstacleQuery q(fixture().map);
  Halfspace h[kSamples];
  std::size_t i = 0;
  for (auto _ : state) {
    q.halfspaces(fixture().paths[i++ % fixture().paths.size()].data(), kSamples, h);
    benchmark::DoNotOptimize(h[0].offset);
  }
}

void BM_VerifyOnly(benchmark::State& state) {
  ObstacleQuery q(fixture().map);
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(q.verify(fixture().paths[i++ % fixture().paths.size()].data(), kSamples).clearance);
}

void BM_NaivePeriod(benchmark::State& state) {
  ObstacleQuery q(fixture().map);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(naive_period(q, fixture().paths[i++ % fixture().paths.size()]));
}

template <class F>
double median_ms(F&& f, int repetitions) {
  std::vector<double> t;
  for (int r = 0; r < repetitions; ++r) {
    const auto a = std::chrono::steady_clock::now();
    f(r);
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string map_name = "hall";
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--map") == 0 && i + 1 < argc)
      map_name = argv[++i];
    else
      args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  try {
    fixture().map = load_map(resolve_map_path(map_name));
  } catch (const std::exception& e) {
    std::cerr << "safewalk-bench-obstacles: " << e.what() << "\n";
    return 1;
  }
  make_paths(fixture());
  const Bounds2d b = fixture().map->obstacle_bounds();
  std::printf("map %s: %.1f x %.1f m at %.2f m, %zu obstacle voxels, %zu cells; %zu paths of %d samples\n",
              fixture().map->source().c_str(), b.max.x() - b.min.x(), b.max.y() - b.min.y(),
              fixture().map->resolution(), fixture().map->obstacle_voxels(), fixture().map->obstacle_cells(),
              fixture().paths.size(), kSamples);
  benchmark::RegisterBenchmark("obstacle_period/fcl_octree", BM_ObstaclePeriod, FclCheck::Octree)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("obstacle_period/fcl_nearest", BM_ObstaclePeriod, FclCheck::Nearest)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("obstacle_period/fcl_none", BM_ObstaclePeriod, FclCheck::None)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("obstacle_period/path", BM_ObstaclePeriodPerPath)
      ->DenseRange(0, static_cast<int>(fixture().paths.size()) - 1)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("halfspaces_only", BM_HalfspacesOnly)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("verify_only", BM_VerifyOnly)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("naive_period", BM_NaivePeriod)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  // The summary: medians of single periods over the same paths (default
  // settings, FCL octree check), then the lighter verify modes.
  const auto& paths = fixture().paths;
  Halfspace h[kSamples];
  double sink = 0.0;
  const int reps = 40 * static_cast<int>(paths.size());
  ObstacleQuery q(fixture().map);
  const double naive = median_ms([&](int r) { sink += naive_period(q, paths[r % paths.size()]); }, 5 * static_cast<int>(paths.size()));
  for (FclCheck mode : {FclCheck::Nearest, FclCheck::None}) {
    ObstacleQuery light(fixture().map, with(mode));
    const double t = median_ms([&](int r) { sink += period(light, paths[r % paths.size()], h); }, reps);
    std::printf("  verify with fcl_check=%s: %.4f ms vs naive %.3f ms: %.0fx\n", to_string(mode), t, naive, naive / t);
  }
  const double ours = median_ms([&](int r) { sink += period(q, paths[r % paths.size()], h); }, reps);
  std::printf("obstacles: %.4f ms vs naive %.3f ms: %.0fx%s\n", ours, naive, naive / ours, sink == 1.2345 ? " " : "");
  return 0;
}
