// Internal: the precomputation of an ObstacleMap shared with ObstacleQuery.
#pragma once

#include "safewalk/obstacles/obstacle_map.hpp"

#include <fcl/geometry/octree/octree.h>
#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace safewalk::obstacles {

/// Lower-left corner of one boundary cell's square (side = resolution), and
/// the centre height of one obstacle voxel of that column (for FCL checks).
struct CellSquare {
  double x;
  double y;
  double z;
};

/// 2D footprint grid of the obstacle voxels at the octree's leaf resolution.
/// Cell (i, j) covers x in [x0 + i*res, x0 + (i+1)*res), y likewise; outside
/// the grid everything is free.
struct FootprintGrid {
  double res = 0.0;
  double x0 = 0.0, y0 = 0.0;  ///< m, lower-left corner of cell (0, 0)
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> occupied;  ///< nx*ny, index i + nx*j

  // Boundary cells (occupied with a free 4-neighbour or on the grid edge): the
  // only cells that can hold the nearest obstacle point of an outside point.
  // Bucketed on a coarse grid of bucket_cells x bucket_cells cells, CSR.
  int bucket_cells = 1;
  int nbx = 0, nby = 0;
  double bucket_size = 0.0;            ///< m = bucket_cells * res
  std::vector<int> bucket_start;       ///< nbx*nby + 1
  std::vector<CellSquare> squares;     ///< boundary cells, grouped by bucket

  bool occupied_at(int i, int j) const {
    return i >= 0 && j >= 0 && i < nx && j < ny && occupied[static_cast<std::size_t>(i + nx * j)] != 0;
  }
};

struct ObstacleMap::Data {
  std::string source;
  MapOptions options;
  std::unique_ptr<octomap::OcTree> tree;                 ///< as loaded
  std::shared_ptr<const octomap::OcTree> obstacle_tree;  ///< body-band obstacle voxels only
  std::shared_ptr<fcl::OcTree<double>> fcl_tree;
  std::size_t obstacle_voxels = 0;
  std::size_t obstacle_cells = 0;
  Bounds2d bounds;
  FootprintGrid grid;
};

/// Builds ObstacleMaps (the only friend of its constructor).
struct MapFactory {
  static std::shared_ptr<const ObstacleMap> make(std::unique_ptr<octomap::OcTree> tree, const MapOptions& options,
                                                 const std::string& name);
};

}  // namespace safewalk::obstacles
