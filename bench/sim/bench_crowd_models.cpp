// The people's update of one control period (tau = 0.1 s) per crowd model,
// for the 16-person crowd of section 8.2 with the robot walking into it,
// without a map and beside a wall (the nearest-wall look-up per person and
// sub-step). Compare with one planner period (safewalk-bench-planner).
#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/sim/crowd_models.hpp"

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

using namespace safewalk;
using namespace safewalk::sim;

namespace {

constexpr double kPeriod = 0.1;   // s, the planner's tau
constexpr int kPersons = 16;      // M of section 8.2
constexpr int kPeriods = 200;     // a 20 s run: the crowd is reset after it

std::shared_ptr<const obstacles::ObstacleMap> wall_map() {
  // A wall along the crowd's way at y = 3 .. 3.2, x from -2 to 14.
  const std::string yaml =
      "resolution: 0.05\nbounds: {min: [-3, -5, -0.05], max: [15, 5, 2.5]}\nfloor: {thickness: 0.05}\n"
      "obstacles:\n  - {type: wall, from: [-2.0, 3.1], to: [14.0, 3.1], thickness: 0.2, height: 2.0}\n";
  const auto tree = obstacles::build_octree(obstacles::parse_map_description(yaml, "bench_wall"));
  return obstacles::make_map(*tree, obstacles::MapOptions{}, "bench_wall");
}

void crowd_period(benchmark::State& state, CrowdModelKind kind, bool with_map) {
  CrowdGeneratorParams g;
  g.persons = kPersons;
  g.seed = 1;
  g.mix.group_size_weights = {6.0, 2.0, 1.0};
  g.mix.standing_fraction = 0.1;
  std::vector<std::uint32_t> groups;
  const std::vector<Person> start = generate_crowd(g, 1, &groups);
  CrowdModelParams params;
  params.kind = kind;
  const auto map = with_map ? wall_map() : nullptr;
  auto model = make_crowd_model(params, agents_of(start, groups), map);
  std::vector<Person> people = start;
  RobotDisc robot{Vec2::Zero(), Vec2(0.5, 0.0), 0.5};
  int k = 0;
  for (auto _ : state) {
    model->step(people, robot, kPeriod);
    robot.position += kPeriod * robot.velocity;
    benchmark::DoNotOptimize(people.data());
    if (++k == kPeriods) {  // a new run, outside the timing
      state.PauseTiming();
      k = 0;
      people = start;
      robot.position = Vec2::Zero();
      model = make_crowd_model(params, agents_of(start, groups), map);
      state.ResumeTiming();
    }
  }
  state.SetLabel(std::string(to_string(kind)) + (with_map ? ", wall" : "") + ", 16 people, one 0.1 s period");
}

}  // namespace

BENCHMARK_CAPTURE(crowd_period, inattentive, CrowdModelKind::Inattentive, false);
BENCHMARK_CAPTURE(crowd_period, social_force, CrowdModelKind::SocialForce, false);
BENCHMARK_CAPTURE(crowd_period, orca, CrowdModelKind::Orca, false);
BENCHMARK_CAPTURE(crowd_period, social_force_wall, CrowdModelKind::SocialForce, true);
BENCHMARK_CAPTURE(crowd_period, orca_wall, CrowdModelKind::Orca, true);

BENCHMARK_MAIN();
