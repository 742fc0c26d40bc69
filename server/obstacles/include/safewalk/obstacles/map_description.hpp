// safewalk::obstacles — readable map descriptions (config/maps/*.yaml) and
// their voxelization into an OctoMap, used by safewalk-mapgen. The format is
// documented in docs/obstacles.md.
//
// Voxelization rule (exact, testable voxel by voxel): a leaf voxel of the
// octree grid (cube of side `resolution` with corners at integer multiples of
// it, octomap's grid) is occupied iff its centre lies inside the floor slab or
// inside at least one primitive (boundaries inclusive, 1e-9 m tolerance), and
// inside the description's bounds. Nothing else is written (no free voxels).
#pragma once

#include <Eigen/Core>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace safewalk::obstacles {

/// A bad description: "<file>:<line>: <where>: <what> (got <value>)", e.g.
///   corridor.yaml:14: obstacles[2] (wall): 'thickness' must be > 0 (got -0.2)
///   corridor.yaml:14: obstacles[2] (wall): unknown field 'heigth' (expected: height, ...)
/// The description is read by the strict reader (safewalk::yaml, Style::FileLine):
/// unknown and repeated fields are refused, expected fields listed nearest first.
class DescriptionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One primitive; all lengths in m, world frame, z up.
struct Primitive {
  enum class Type { Wall, Box, Pillar, Doorway };
  Type type = Type::Box;
  std::string name;                      ///< optional label, for messages
  int line = 0;                          ///< 1-based line in the description
  // wall / doorway: the segment from -> to at floor level, full thickness
  // across it, z in [base, base + height]
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();
  double thickness = 0.0;
  // doorway only: gap of gap_width along the wall, centred on the projection
  // of gap_center onto the wall (the gap is free over the whole height)
  Eigen::Vector2d gap_center = Eigen::Vector2d::Zero();
  double gap_width = 0.0;
  // box: axis-aligned [min, max]
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  // pillar: vertical circular cylinder
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  // wall, doorway, pillar
  double base = 0.0;
  double height = 0.0;

  /// True when the point (m) is inside the primitive (boundaries inclusive).
  bool contains(const Eigen::Vector3d& p) const;
  /// Axis-aligned bounding box of the primitive (for voxel loops).
  void bounding_box(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const;
};
const char* to_string(Primitive::Type t);  ///< "wall", "box", "pillar", "doorway"

struct MapDescription {
  std::string source;                    ///< file it was read from (messages)
  double resolution = 0.05;              ///< m, leaf voxel size
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero();  ///< m; voxels outside are dropped
  Eigen::Vector3d bounds_max = Eigen::Vector3d::Zero();
  bool floor = false;                    ///< a floor slab z in [-floor_thickness, 0] over the bounds
  double floor_thickness = 0.05;         ///< m
  std::vector<Primitive> primitives;

  /// True when the point is occupied by the description: inside the bounds
  /// and inside the floor slab or a primitive.
  bool occupied(const Eigen::Vector3d& p) const;
};

/// Parses and validates a description file. Throws DescriptionError.
MapDescription load_map_description(const std::string& path);
/// Same from YAML text; `source` names it in messages.
MapDescription parse_map_description(const std::string& yaml_text, const std::string& source);

/// Voxelizes the description (see the rule above). resolution_override > 0
/// replaces the description's resolution. The tree holds occupied leaves at
/// the clamping maximum, inner occupancy updated, pruned.
std::unique_ptr<octomap::OcTree> build_octree(const MapDescription& description,
                                              double resolution_override = 0.0);

/// Writes the tree: ".bt" (binary, writeBinary) or ".ot" (full, write),
/// creating the parent folder. Throws std::runtime_error("cannot write ...").
void write_octree(const octomap::OcTree& tree, const std::string& path);

}  // namespace safewalk::obstacles
