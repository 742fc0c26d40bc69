// Brute force over a map's obstacle voxels, independent of ObstacleQuery and
// of the footprint grid: the OctoMap file is read with octomap itself, its
// occupied leaves split into leaf-resolution layers and kept by the rule of
// obstacle_map.hpp (tests/obstacles/oracle.hpp), then deduplicated into xy
// squares. distance() is the exact distance from a point to the nearest square.
#pragma once

#include "../obstacles/oracle.hpp"

#include <Eigen/Core>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace safewalk::sim::testing {

class MapOracle {
 public:
  /// Reads `bt_file` (binary OctoMap); the body band is the default one
  /// (floor up to 0.05 m, body z in [0.05, body_height]).
  explicit MapOracle(const std::string& bt_file, double body_height = 1.5) {
    octomap::OcTree tree(0.1);
    if (!tree.readBinary(bt_file)) throw std::runtime_error("cannot read " + bt_file);
    std::set<std::tuple<long, long, long, long>> seen;  // squares, in units of 1e-6 m
    auto key = [](double v) { return std::lround(v * 1e6); };
    for (const auto& b : oracle::obstacle_boxes(tree)) {
      if (!oracle::body_obstacle(b.z0, b.z1, 0.05, 0.05, body_height)) continue;
      if (seen.insert({key(b.x0), key(b.x1), key(b.y0), key(b.y1)}).second) squares_.push_back(b);
    }
  }

  /// Distance (m) from p to the nearest obstacle square (0 inside one).
  double distance(const Eigen::Vector2d& p) const { return oracle::brute_distance(squares_, p); }
  std::size_t squares() const { return squares_.size(); }

 private:
  std::vector<oracle::VoxelBox> squares_;
};

}  // namespace safewalk::sim::testing
