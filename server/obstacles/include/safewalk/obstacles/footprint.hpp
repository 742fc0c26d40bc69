// safewalk::obstacles — the map seen from above: the xy footprint of the
// obstacle voxels of an ObstacleMap, for pictures (scripts/plot_run.py) and
// for independent checks of run logs (scripts/check_runlog.py).
//
// Frame and units: world frame xy (x forward, y left), metres. The grid has
// the map's leaf resolution and octomap's cell boundaries: cell (i, j) covers
// x in [origin.x + i*resolution, origin.x + (i+1)*resolution), y likewise.
// A cell is occupied iff at least one obstacle voxel of the body (the rule of
// obstacle_map.hpp: occupied, above the floor, overlapping the body band)
// lies in its column. Outside the grid everything is free.
#pragma once

#include "safewalk/obstacles/obstacle_map.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace safewalk::obstacles {

/// 2D occupancy of the obstacle voxels (see the file comment).
struct Footprint {
  double resolution = 0.0;                          ///< m, side of a cell
  Eigen::Vector2d origin = Eigen::Vector2d::Zero(); ///< m, lower-left corner of cell (0, 0)
  int width = 0;                                    ///< cells along x
  int height = 0;                                   ///< cells along y
  std::vector<std::uint8_t> occupied;               ///< width*height, row-major: index i + width*j; 1 occupied

  bool occupied_at(int i, int j) const {
    return i >= 0 && j >= 0 && i < width && j < height &&
           occupied[static_cast<std::size_t>(i) + static_cast<std::size_t>(width) * static_cast<std::size_t>(j)] != 0;
  }
  std::size_t occupied_cells() const;  ///< number of occupied cells (= ObstacleMap::obstacle_cells())
};

/// The footprint of `map`'s obstacle voxels (its options' body band).
Footprint obstacle_footprint(const ObstacleMap& map);

/// Writes the footprint as JSON, the format scripts/plot_run.py and
/// scripts/check_runlog.py read:
///   {"resolution": m, "origin": [x, y], "width": nx, "height": ny,
///    "data": [row-major 0/1, y rows from the origin], "source": "<map file>",
///    "occupied_cells": n}
/// Coordinates in shortest round-trip form. `source` names the map (may be "").
/// Creates the parent folder; throws std::runtime_error("cannot write <path>").
void write_footprint_json(const Footprint& footprint, const std::string& path, const std::string& source = "");

}  // namespace safewalk::obstacles
