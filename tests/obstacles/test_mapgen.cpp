// The map tool: its output holds exactly the described geometry at the given
// resolution (voxel by voxel, against sets written down by hand here); bad
// descriptions are refused naming the line and field; the shipped maps.
#include "oracle.hpp"

#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <tuple>

using namespace safewalk::obstacles;
namespace fs = std::filesystem;

namespace {

using Voxel = std::tuple<int, int, int>;  // integer voxel index: centre (k + 0.5) * res

// Resolution 0.1; every boundary is a multiple of 0.1, so the expected voxel
// sets are integer ranges, written independently of the tool's code.
const char* kDescription = R"(
resolution: 0.1
bounds: {min: [-1, -1, -0.1], max: [4, 3, 2]}
floor: {thickness: 0.1}
obstacles:
  - {type: box, min: [0.0, 0.0, 0.0], max: [1.0, 0.5, 0.5]}
  - {type: box, center: [-0.5, 2.5, 0.25], size: [0.2, 0.4, 0.5]}
  - {type: wall, from: [0, 2], to: [2, 2], thickness: 0.2, height: 1.0}
  - {type: doorway, from: [3, -1], to: [3, 3], thickness: 0.2, height: 1.0, gap_center: [3, 1], gap_width: 1.0}
  - {type: pillar, center: [1.5, -0.5], radius: 0.3, height: 0.5}
  - {type: box, min: [3.5, 2.5, 0], max: [6, 5, 1]}   # clipped by the bounds to x < 4, y < 3
)";

std::set<Voxel> expected_voxels() {
  std::set<Voxel> v;
  auto range = [&](int x0, int x1, int y0, int y1, int z0, int z1) {  // inclusive
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) v.insert({x, y, z});
  };
  range(-10, 39, -10, 29, -1, -1);  // floor z in [-0.1, 0] over the bounds
  range(0, 9, 0, 4, 0, 4);          // box [0,1] x [0,0.5] x [0,0.5]
  range(-6, -5, 23, 26, 0, 4);      // box x [-0.6,-0.4], y [2.3,2.7], z [0, 0.5]
  range(0, 19, 19, 20, 0, 9);       // wall y in [1.9, 2.1], x in [0, 2], z in [0, 1]
  range(29, 30, -10, 4, 0, 9);      // doorway x in [2.9, 3.1]: y in [-1, 0.5] ...
  range(29, 30, 15, 29, 0, 9);      // ... and y in [1.5, 3]
  range(35, 39, 25, 29, 0, 9);      // clipped box
  for (int y = -9; y <= 0; ++y)     // pillar: centres within 0.3 of (1.5, -0.5)
    for (int x = 11; x <= 18; ++x) {
      const double cx = (x + 0.5) * 0.1 - 1.5, cy = (y + 0.5) * 0.1 + 0.5;
      if (cx * cx + cy * cy <= 0.09 + 1e-12)
        for (int z = 0; z <= 4; ++z) v.insert({x, y, z});
    }
  return v;
}

// Every voxel of the tree at leaf resolution (pruned leaves expanded).
std::set<Voxel> voxels_of(const octomap::OcTree& t) {
  std::set<Voxel> v;
  const double r = t.getResolution();
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    if (!t.isNodeOccupied(*it)) continue;
    const int n = static_cast<int>(std::lround(it.getSize() / r));
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const int x0 = static_cast<int>(std::lround((c.x() - 0.5 * it.getSize()) / r));
    const int y0 = static_cast<int>(std::lround((c.y() - 0.5 * it.getSize()) / r));
    const int z0 = static_cast<int>(std::lround((c.z() - 0.5 * it.getSize()) / r));
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) v.insert({x0 + x, y0 + y, z0 + z});
  }
  return v;
}

std::string tmp(const std::string& name) {
  const std::string d = oracle::temp_path("mapgen");
  fs::create_directories(d);
  return d + "/" + name;
}

void expect_same(const std::set<Voxel>& got, const std::set<Voxel>& want) {
  EXPECT_EQ(got.size(), want.size());
  int shown = 0;
  for (const auto& v : want)
    if (!got.count(v) && shown++ < 5) ADD_FAILURE() << "missing voxel " << std::get<0>(v) << " " << std::get<1>(v) << " " << std::get<2>(v);
  for (const auto& v : got)
    if (!want.count(v) && shown++ < 10) ADD_FAILURE() << "extra voxel " << std::get<0>(v) << " " << std::get<1>(v) << " " << std::get<2>(v);
}

TEST(obstacles_MapDescription, BuildHoldsExactlyTheDescribedVoxels) {
  const MapDescription d = parse_map_description(kDescription, "test.yaml");
  EXPECT_EQ(d.primitives.size(), 6u);
  auto tree = build_octree(d);
  EXPECT_DOUBLE_EQ(tree->getResolution(), 0.1);
  expect_same(voxels_of(*tree), expected_voxels());
}

TEST(obstacles_MapDescription, ResolutionOverrideRevoxelizes) {
  const MapDescription d = parse_map_description(kDescription, "test.yaml");
  auto tree = build_octree(d, 0.05);
  EXPECT_DOUBLE_EQ(tree->getResolution(), 0.05);
  // at 0.05 each expected 0.1 voxel is 8 voxels (all boundaries stay on the grid),
  // except the pillar whose disc is re-sampled: compare the rest
  std::set<Voxel> want;
  for (const auto& [x, y, z] : expected_voxels())
    if (!(x >= 11 && x <= 18 && y >= -9 && y <= 0 && z >= 0))
      for (int k = 0; k < 8; ++k) want.insert({2 * x + (k & 1), 2 * y + ((k >> 1) & 1), 2 * z + (k >> 2)});
  for (int y = -18; y <= 1; ++y)
    for (int x = 22; x <= 37; ++x) {
      const double cx = (x + 0.5) * 0.05 - 1.5, cy = (y + 0.5) * 0.05 + 0.5;
      if (cx * cx + cy * cy <= 0.09 + 1e-12)
        for (int z = 0; z <= 9; ++z) want.insert({x, y, z});
    }
  expect_same(voxels_of(*tree), want);
}

TEST(obstacles_Mapgen, ToolWritesTheDescribedMap) {
  const std::string in = tmp("tool.yaml"), out = tmp("tool.bt");
  std::ofstream(in) << kDescription;
  fs::remove(out);
  const std::string cmd = std::string(SAFEWALK_MAPGEN) + " --in " + in + " --out " + out + " > " + tmp("tool.log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  octomap::OcTree t(0.1);
  ASSERT_TRUE(t.readBinary(out));
  expect_same(voxels_of(t), expected_voxels());
  // .ot output and --resolution
  const std::string ot = tmp("tool.ot");
  ASSERT_EQ(std::system((std::string(SAFEWALK_MAPGEN) + " --in " + in + " --out " + ot + " --resolution 0.05 > /dev/null").c_str()), 0);
  auto map = load_map(ot);
  EXPECT_DOUBLE_EQ(map->resolution(), 0.05);
}

TEST(obstacles_Mapgen, ToolRefusesABadDescriptionWithOneLine) {
  const std::string in = tmp("bad.yaml"), log = tmp("bad.log");
  std::ofstream(in) << "resolution: 0.05\nbounds: {min: [0, 0, 0], max: [1, 1, 1]}\nobstacles:\n"
                       "  - {type: wall, from: [0, 0], to: [1, 0], thickness: -0.2, height: 1}\n";
  const int rc = std::system((std::string(SAFEWALK_MAPGEN) + " --in " + in + " --out " + tmp("bad.bt") + " 2> " + log).c_str());
  EXPECT_NE(rc, 0);
  std::ifstream f(log);
  std::string line, rest;
  std::getline(f, line);
  EXPECT_FALSE(std::getline(f, rest)) << "one line only";
  EXPECT_EQ(line, "safewalk-mapgen: " + in + ":4: obstacles[0] (wall): 'thickness' must be > 0 (got -0.2)");
}

std::string parse_error(const std::string& yaml) {
  try {
    parse_map_description(yaml, "m.yaml");
  } catch (const DescriptionError& e) {
    return e.what();
  }
  return "";
}

TEST(obstacles_MapDescription, BadDescriptionsNameLineAndField) {
  const std::string head = "resolution: 0.05\nbounds: {min: [0, 0, 0], max: [5, 5, 2]}\nobstacles:\n";
  EXPECT_EQ(parse_error(head + "  - {type: pillar, center: [1, 1], height: 1}\n"),
            "m.yaml:4: obstacles[0] (pillar): missing 'radius'");
  EXPECT_EQ(parse_error(head + "  - {type: box, center: [1, 1, 1], size: [1, 0, 1]}\n"),
            "m.yaml:4: obstacles[0] (box): 'size' must be > 0 in x, y and z (got [1, 0, 1])");
  EXPECT_EQ(parse_error(head + "  - {type: cone, center: [1, 1]}\n"),
            "m.yaml:4: obstacles[0] (cone): unknown type 'cone' (expected wall, box, pillar or doorway)");
  EXPECT_EQ(parse_error(head + "  - {type: wall, from: [1, 1], to: [2], thickness: 0.1, height: 1}\n"),
            "m.yaml:4: obstacles[0] (wall): 'to' must be a list of 2 numbers (got [2])");
  EXPECT_EQ(parse_error(head + "  - {type: pillar, center: [1, 1], radius: abc, height: 1}\n"),
            "m.yaml:4: obstacles[0] (pillar): 'radius' must be a number (got abc)");
  EXPECT_EQ(parse_error(head + "  - {type: pillar, center: [1, 1], radius: 0.2, heigth: 1}\n"),
            "m.yaml:4: obstacles[0] (pillar): unknown field 'heigth' (expected: height, center, type, name, radius, base)");
  EXPECT_EQ(parse_error(head + "  - {type: doorway, from: [0, 1], to: [4, 1], thickness: 0.2, height: 2, gap_center: [2, 2], gap_width: 1}\n"),
            "m.yaml:4: obstacles[0] (doorway): 'gap_center' must lie on the wall (it is 1 m off its centre line)");
  EXPECT_EQ(parse_error(head + "  - {type: doorway, from: [0, 1], to: [4, 1], thickness: 0.2, height: 2, gap_center: [3.8, 1], gap_width: 1}\n"),
            "m.yaml:4: obstacles[0] (doorway): the gap [3.3, 4.3] m along the wall must lie within the wall's length 4 m");
  EXPECT_EQ(parse_error(head + "  - {type: pillar, center: [10, 10], radius: 0.2, height: 1}\n"),
            "m.yaml:4: obstacles[0] (pillar): lies entirely outside the bounds");
  EXPECT_EQ(parse_error("resolution: 0\nbounds: {min: [0, 0, 0], max: [5, 5, 2]}\nfloor: true\n"),
            "m.yaml:1: map: 'resolution' must be in [0.001, 1] m (got 0)");
  EXPECT_EQ(parse_error("resolution: 0.05\nfloor: true\n"), "m.yaml:1: bounds: missing 'bounds: {min: [x, y, z], max: [x, y, z]}'");
  EXPECT_EQ(parse_error("resolution: 0.05\nbounds: {min: [0, 0, 0], max: [5, 5, 2]\n").rfind("m.yaml:", 0), 0u);
  EXPECT_EQ(parse_error("resolution: 0.05\nbounds: {min: [0, 0, 0], max: [5, 5, 2]}\n"),
            "m.yaml:1: map: nothing to build: no 'obstacles' and no 'floor'");
  EXPECT_EQ(parse_error(head + "  - {type: pillar, center: [1, 1], radius: 0.2, height: 1, radius: 0.3}\n"),
            "m.yaml:4: obstacles[0]: duplicate field 'radius' (first at line 4)");
  EXPECT_EQ(parse_error("resolution: 0.05\nbounds: {min: [0, 0, -1], max: [5, 5, 2], maxx: [1, 1, 1]}\nfloor: true\n"),
            "m.yaml:2: bounds: unknown field 'maxx' (expected: max, min)");
  EXPECT_EQ(parse_error("resolution: 0.05\nbounds: {min: [0, 0, -1], max: [5, 5, 2]}\nfloor: true\nobstacle: []\n"),
            "m.yaml:4: map: unknown field 'obstacle' (expected: obstacles, name, bounds, floor, resolution, description)");
  EXPECT_EQ(parse_error("resolution: 0.05\nbounds: {min: [0, 0, 0], max: [5, 5, 2]}\nfloor: {thickness: -1}\n"),
            "m.yaml:3: floor: 'thickness' must be > 0 (got -1)");
}

// The shipped descriptions: the built maps (safewalk_maps) are the
// voxelization of their description, and the robot fits along its way.
class obstacles_Shipped : public ::testing::TestWithParam<const char*> {};

TEST_P(obstacles_Shipped, BuiltMapMatchesItsDescription) {
  const std::string name = GetParam();
  const MapDescription d = load_map_description(std::string(SAFEWALK_SOURCE_DIR) + "/config/maps/" + name + ".yaml");
  EXPECT_DOUBLE_EQ(d.resolution, 0.05);
  octomap::OcTree built(0.05);
  ASSERT_TRUE(built.readBinary(generated_map_dir() + "/" + name + ".bt"));
  // voxel by voxel over the bounds: occupied iff the description says so
  const std::set<Voxel> got = voxels_of(built);
  std::size_t want = 0;
  const double r = d.resolution;
  for (int z = static_cast<int>(std::floor(d.bounds_min.z() / r)); (z + 0.5) * r <= d.bounds_max.z(); ++z)
    for (int y = static_cast<int>(std::floor(d.bounds_min.y() / r)); (y + 0.5) * r <= d.bounds_max.y(); ++y)
      for (int x = static_cast<int>(std::floor(d.bounds_min.x() / r)); (x + 0.5) * r <= d.bounds_max.x(); ++x) {
        const bool occ = d.occupied(Eigen::Vector3d((x + 0.5) * r, (y + 0.5) * r, (z + 0.5) * r));
        want += occ;
        if (occ != (got.count({x, y, z}) > 0)) {
          ADD_FAILURE() << name << ": voxel " << x << " " << y << " " << z << (occ ? " missing" : " extra");
          return;
        }
      }
  EXPECT_EQ(got.size(), want);
}

INSTANTIATE_TEST_SUITE_P(Maps, obstacles_Shipped, ::testing::Values("corridor", "doorway", "hall"));

// Free width >= 1.6 m along the walking line: at every x on the way there is a
// y where the body (radius 0.5) has >= 0.3 m of clearance, and the walls are
// where the comments say.
TEST(obstacles_ShippedGeometry, CorridorAndDoorwayLeaveRoomToWalk) {
  struct Way {
    const char* name;
    double x0, x1;
  };
  for (const Way& w : {Way{"corridor", 0.0, 12.5}, Way{"doorway", 0.0, 8.0}}) {
    ObstacleQuery q(load_map(resolve_map_path(w.name)));
    for (double x = w.x0; x <= w.x1; x += 0.05) {
      double best = -1.0;
      for (double y = -1.5; y <= 1.5; y += 0.01) best = std::max(best, q.distance(Eigen::Vector2d(x, y)));
      EXPECT_GE(best, 0.8 - 1e-9) << w.name << " at x = " << x;
    }
  }
  ObstacleQuery c(load_map(resolve_map_path("corridor")));
  EXPECT_NEAR(c.distance(Eigen::Vector2d(1.0, 0.0)), 1.7, 1e-9);   // walls' inner faces at y = +-1.7
  EXPECT_NEAR(c.distance(Eigen::Vector2d(3.0, 0.0)), 0.8, 0.02);   // pillar pair edge at |y| = 0.8
  ObstacleQuery d(load_map(resolve_map_path("doorway")));
  EXPECT_NEAR(d.distance(Eigen::Vector2d(4.0, 0.0)), 0.9, 1e-9);   // door 1.8 m wide
  EXPECT_NEAR(d.distance(Eigen::Vector2d(3.0, 2.0)), 0.9, 1e-9);   // dividing wall face at x = 3.9
}

}  // namespace
