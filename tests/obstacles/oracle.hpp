// Test oracle: seeded random octomaps and brute force over their voxels,
// written independently of the library's precomputation.
#pragma once

#include <Eigen/Core>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace oracle {

/// xy footprint [x0, x1] x [y0, y1] and z extent of one obstacle voxel (leaf).
struct VoxelBox {
  double x0, x1, y0, y1, z0, z1;
};

/// The documented rule (obstacle_map.hpp) with the default MapOptions:
/// floor when top <= 0.05; otherwise an obstacle when it overlaps [0.05, 1.5].
inline bool body_obstacle(double bottom, double top, double floor_height = 0.05, double floor_clearance = 0.05,
                          double body_height = 1.5) {
  const double eps = 1e-9;
  if (top <= floor_height + eps) return false;
  return top >= floor_clearance - eps && bottom <= body_height + eps;
}

/// Every occupied leaf, split into leaf-resolution z layers, kept when the
/// layer is an obstacle of the body. One box per kept layer.
inline std::vector<VoxelBox> obstacle_boxes(const octomap::OcTree& tree) {
  std::vector<VoxelBox> boxes;
  const double res = tree.getResolution();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double s = it.getSize();
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const int layers = static_cast<int>(std::lround(s / res));
    for (int k = 0; k < layers; ++k) {
      const double z0 = c.z() - 0.5 * s + k * res;
      if (body_obstacle(z0, z0 + res))
        boxes.push_back({c.x() - 0.5 * s, c.x() + 0.5 * s, c.y() - 0.5 * s, c.y() + 0.5 * s, z0, z0 + res});
    }
  }
  return boxes;
}

inline double rect_distance(const VoxelBox& b, const Eigen::Vector2d& p) {
  const double dx = std::max({b.x0 - p.x(), 0.0, p.x() - b.x1});
  const double dy = std::max({b.y0 - p.y(), 0.0, p.y() - b.y1});
  return std::sqrt(dx * dx + dy * dy);
}

/// Brute-force distance from the axis point p to the nearest obstacle
/// footprint (0 when on or inside one); index of that box in *which.
inline double brute_distance(const std::vector<VoxelBox>& boxes, const Eigen::Vector2d& p, int* which = nullptr) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const double d = rect_distance(boxes[i], p);
    if (d < best) {
      best = d;
      if (which) *which = static_cast<int>(i);
    }
  }
  return best;
}

/// True when p is strictly inside some footprint.
inline bool strictly_inside(const std::vector<VoxelBox>& boxes, const Eigen::Vector2d& p, double tol = 1e-9) {
  for (const auto& b : boxes)
    if (p.x() > b.x0 + tol && p.x() < b.x1 - tol && p.y() > b.y0 + tol && p.y() < b.y1 - tol) return true;
  return false;
}

/// A seeded random place: floor, boxes (some large and aligned so that
/// octomap prunes them), pillars (discs of voxels), a low step that the body
/// still touches, an overhead beam above the body (not an obstacle), and a
/// thin layer just above the floor height.
inline std::unique_ptr<octomap::OcTree> random_map(unsigned seed, double res, double size_x = 12.0,
                                                   double size_y = 8.0) {
  std::mt19937 rng(seed);
  auto tree = std::make_unique<octomap::OcTree>(res);
  const float occ = tree->getClampingThresMaxLog();
  auto set = [&](double x, double y, double z) { tree->setNodeValue(tree->coordToKey(x, y, z), occ, true); };
  auto fill_box = [&](double x0, double x1, double y0, double y1, double z0, double z1) {
    for (double z = z0 + 0.5 * res; z < z1; z += res)
      for (double y = y0 + 0.5 * res; y < y1; y += res)
        for (double x = x0 + 0.5 * res; x < x1; x += res) set(x, y, z);
  };
  auto snap = [res](double v) { return std::round(v / res) * res; };
  std::uniform_real_distribution<double> ux(0.0, size_x), uy(0.0, size_y), us(0.1, 1.2), uh(0.3, 2.0);
  // floor slab z in [-res, 0] and a layer z in [0, res] (top <= 0.05: floor too at res 0.05)
  fill_box(0, size_x, 0, size_y, -res, 0.0);
  const int boxes = 4 + static_cast<int>(rng() % 4);
  for (int i = 0; i < boxes; ++i) {
    const double x0 = snap(ux(rng)), y0 = snap(uy(rng));
    fill_box(x0, x0 + snap(us(rng)) + res, y0, y0 + snap(us(rng)) + res, 0.0, snap(uh(rng)));
  }
  const int pillars = 3 + static_cast<int>(rng() % 4);
  std::uniform_real_distribution<double> ur(0.1, 0.4);
  for (int i = 0; i < pillars; ++i) {
    const double cx = ux(rng), cy = uy(rng), r = ur(rng), h = snap(uh(rng));
    for (double y = snap(cy - r) - res; y <= cy + r + res; y += res)
      for (double x = snap(cx - r) - res; x <= cx + r + res; x += res)
        if ((x + 0.5 * res - cx) * (x + 0.5 * res - cx) + (y + 0.5 * res - cy) * (y + 0.5 * res - cy) <= r * r)
          fill_box(x, x + res, y, y + res, 0.0, h);
  }
  // a low step (top 0.2 m, the body band starts at 0.05 m): an obstacle
  { const double x0 = snap(ux(rng)), y0 = snap(uy(rng)); fill_box(x0, x0 + 0.5, y0, y0 + 0.3, 0.0, 0.2); }
  // an overhead beam z in [1.8, 2.0]: above the body, not an obstacle
  { const double y0 = snap(uy(rng)); fill_box(0.0, size_x, y0, y0 + 0.3, 1.8, 2.0); }
  // a large aligned block (pruned into big leaves)
  { const double x0 = snap(ux(rng) / 0.8) * 0.8 / 1.0, y0 = snap(uy(rng)); fill_box(x0, x0 + 1.6, y0, y0 + 1.6, 0.0, 1.6); }
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

inline std::string temp_path(const std::string& name) {
  return std::string(SAFEWALK_BINARY_DIR) + "/tests/obstacles/tmp/" + name;
}

}  // namespace oracle
