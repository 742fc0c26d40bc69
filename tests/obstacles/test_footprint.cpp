// obstacle_footprint: the 2D occupancy equals the xy footprints of the
// obstacle voxels found by brute force over the octree's leaves (oracle.hpp),
// cell by cell; write_footprint_json writes exactly that grid; mapgen
// --occupancy writes the same file for a shipped map.
#include "oracle.hpp"

#include "safewalk/obstacles/footprint.hpp"
#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <utility>

using namespace safewalk::obstacles;

namespace {

// Occupied cells (integer cell indices at resolution res) by brute force: the
// xy squares of every obstacle voxel box of the oracle.
std::set<std::pair<long, long>> brute_cells(const std::vector<oracle::VoxelBox>& boxes, double res) {
  std::set<std::pair<long, long>> cells;
  for (const auto& b : boxes)
    for (double x = b.x0 + 0.5 * res; x < b.x1; x += res)
      for (double y = b.y0 + 0.5 * res; y < b.y1; y += res)
        cells.insert({std::lround(std::floor(x / res)), std::lround(std::floor(y / res))});
  return cells;
}

std::set<std::pair<long, long>> footprint_cells(const Footprint& f) {
  std::set<std::pair<long, long>> cells;
  for (int j = 0; j < f.height; ++j)
    for (int i = 0; i < f.width; ++i)
      if (f.occupied_at(i, j)) {
        const double cx = f.origin.x() + (i + 0.5) * f.resolution;
        const double cy = f.origin.y() + (j + 0.5) * f.resolution;
        cells.insert({std::lround(std::floor(cx / f.resolution)), std::lround(std::floor(cy / f.resolution))});
      }
  return cells;
}

}  // namespace

class obstacles_Footprint : public ::testing::TestWithParam<std::pair<unsigned, double>> {};

TEST_P(obstacles_Footprint, EqualsTheBruteForceFootprintOfTheObstacleVoxels) {
  const auto [seed, res] = GetParam();
  const auto tree = oracle::random_map(seed, res);
  const auto map = make_map(*tree);
  const Footprint f = obstacle_footprint(*map);
  EXPECT_DOUBLE_EQ(f.resolution, res);
  ASSERT_EQ(f.occupied.size(), static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height));
  const auto expected = brute_cells(oracle::obstacle_boxes(*tree), res);
  const auto got = footprint_cells(f);
  EXPECT_EQ(got, expected);
  EXPECT_EQ(f.occupied_cells(), expected.size());
  EXPECT_EQ(f.occupied_cells(), map->obstacle_cells());
  // Cell boundaries on octomap's grid: the origin is a multiple of the resolution.
  EXPECT_NEAR(f.origin.x() / res, std::round(f.origin.x() / res), 1e-9);
  EXPECT_NEAR(f.origin.y() / res, std::round(f.origin.y() / res), 1e-9);
  // The grid is the tight bounding box of the occupied cells.
  const Bounds2d b = map->obstacle_bounds();
  EXPECT_NEAR(f.origin.x(), b.min.x(), 1e-12);
  EXPECT_NEAR(f.origin.y() + f.height * res, b.max.y(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Seeds, obstacles_Footprint,
                         ::testing::Values(std::make_pair(1u, 0.05), std::make_pair(2u, 0.1),
                                           std::make_pair(3u, 0.05)));

TEST(obstacles_FootprintJson, WritesTheGridRowMajorFromTheOrigin) {
  const auto tree = oracle::random_map(4, 0.1);
  const auto map = make_map(*tree, MapOptions{}, "random4");
  const Footprint f = obstacle_footprint(*map);
  const std::string path = oracle::temp_path("footprint") + "/random4.json";
  write_footprint_json(f, path, "random4");
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["resolution"].get<double>(), f.resolution);
  EXPECT_EQ(j["origin"][0].get<double>(), f.origin.x());  // shortest round trip: exact
  EXPECT_EQ(j["origin"][1].get<double>(), f.origin.y());
  ASSERT_EQ(j["width"].get<int>(), f.width);
  ASSERT_EQ(j["height"].get<int>(), f.height);
  EXPECT_EQ(j["source"], "random4");
  EXPECT_EQ(j["occupied_cells"].get<std::size_t>(), f.occupied_cells());
  const auto& data = j["data"];
  ASSERT_EQ(data.size(), f.occupied.size());
  for (int jy = 0; jy < f.height; ++jy)
    for (int ix = 0; ix < f.width; ++ix)
      ASSERT_EQ(data[static_cast<std::size_t>(ix + f.width * jy)].get<int>(), f.occupied_at(ix, jy) ? 1 : 0);
}

TEST(obstacles_FootprintJson, UnwritablePathThrows) {
  const auto map = make_map(*oracle::random_map(5, 0.1));
  const std::string file = oracle::temp_path("footprint") + "/a-file";
  std::filesystem::create_directories(std::filesystem::path(file).parent_path());
  std::ofstream(file) << "x";
  try {
    write_footprint_json(obstacle_footprint(*map), file + "/below.json");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write " + file + "/below.json");
  }
}

TEST(obstacles_FootprintJson, MapgenOccupancyWritesTheShippedCorridorsFootprint) {
  const std::string dir = oracle::temp_path("footprint");
  std::filesystem::create_directories(dir);
  const std::string bt = dir + "/corridor.bt", json_path = dir + "/corridor.json";
  const std::string cmd = std::string(SAFEWALK_MAPGEN) + " --in " + SAFEWALK_SOURCE_DIR +
                          "/config/maps/corridor.yaml --out " + bt + " --occupancy " + json_path + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(json_path);
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto map = load_map(bt);
  const auto expected = brute_cells(oracle::obstacle_boxes(map->octree()), map->resolution());
  std::set<std::pair<long, long>> got;
  const double res = j["resolution"].get<double>();
  const int w = j["width"].get<int>(), h = j["height"].get<int>();
  for (int jy = 0; jy < h; ++jy)
    for (int ix = 0; ix < w; ++ix)
      if (j["data"][static_cast<std::size_t>(ix + w * jy)].get<int>() != 0)
        got.insert({std::lround(std::floor((j["origin"][0].get<double>() + (ix + 0.5) * res) / res)),
                    std::lround(std::floor((j["origin"][1].get<double>() + (jy + 0.5) * res) / res))});
  EXPECT_EQ(got, expected);
  // The corridor's walls: faces at y = +-1.7, so the footprint spans y in [-1.9, 1.9].
  EXPECT_NEAR(j["origin"][1].get<double>(), -1.9, 1e-9);
  EXPECT_NEAR(j["origin"][1].get<double>() + h * res, 1.9, 1e-9);
}
