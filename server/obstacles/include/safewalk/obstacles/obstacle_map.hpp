// safewalk::obstacles — the static map of the place: an OctoMap occupancy
// octree, loaded once at start, immutable afterwards, shared by the planners.
//
// Frames and units: the map's own frame is the world frame of the planner
// (x forward, y left, z up, metres); the floor is the plane z = 0 of the
// shipped maps. Only *occupied* voxels are obstacles; free and unknown space
// are both walkable (the map tool writes occupied voxels only).
//
// The body of the robot against the map is a vertical cylinder spanning the
// "body band" z in [floor_clearance, body_height] (MapOptions). A voxel is an
// obstacle of the body when it is occupied and
//   - its top is above floor_height (otherwise it is floor), and
//   - it overlaps the band in z: top >= floor_clearance and bottom <= body_height
// (comparisons with a 1e-9 m tolerance). Voxels that touch the band exactly
// count as obstacles (conservative). Every obstacle voxel overlaps the band,
// so the 3D distance from the body cylinder to it is purely horizontal: the
// distance from the cylinder axis to the voxel's xy footprint, minus the
// radius. That is what makes the exact 2D precomputation of ObstacleQuery
// equal to the FCL distance (tests/obstacles checks both against brute force).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}
namespace fcl {
template <typename S>
class OcTree;
}

namespace safewalk::obstacles {

/// A map that cannot be used: one line, "map '<path>': <reason>", e.g.
///   map 'x.bt': file not found
///   map 'x.bt': not readable (permission denied)
///   map 'x.ot': not an OcTree (found ColorOcTree)
///   map 'x.bt': truncated or corrupt (<what was wrong>)
///   map 'x.bt': 12 bytes after the node stream (corrupt or not an OctoMap)
///   map 'x.bt': resolution 8.05 m outside [0.001, 1] m (corrupt header?)
///   map 'x.bt': sha256 <actual> is not the pinned <expected>
///   map 'x.bt': empty (no occupied voxels)
///   map 'x.bt': no occupied voxels above the floor
/// Thrown at start (load_map, resolve_map_path); callers print what() and exit
/// non-zero.
class MapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The leaf sizes a map may have, m: finer than 1 mm or coarser than 1 m is
/// no map of a place a walking robot plans in (the body is 0.5 m wide), so
/// load_map refuses it as a corrupt header; safewalk-mapgen writes nothing else.
constexpr double kMinMapResolution = 1e-3;
constexpr double kMaxMapResolution = 1.0;
/// Characters of a SHA-256 digest written in hex.
constexpr std::size_t kSha256HexChars = 64;

/// How the octree is read as obstacles of the body (see the file comment).
/// Validated by load_map/make_map (std::invalid_argument naming the field).
struct MapOptions {
  double floor_height = 0.05;     ///< m; voxels whose top is <= this are floor, never obstacles
  double floor_clearance = 0.05;  ///< m; bottom of the body cylinder
  double body_height = 1.50;      ///< m; top of the body cylinder (> floor_clearance)
  /// The SHA-256 the file must have (64 lower-case hex digits, as sha256_hex
  /// writes it); "" = any. load_map hashes the very bytes it parses (MapError
  /// on a mismatch, with both digests; std::invalid_argument when this is not
  /// 64 lower-case hex digits).
  std::string sha256;
};

/// The SHA-256 of `bytes`, 64 lower-case hex digits (OpenSSL's libcrypto).
std::string sha256_hex(const std::string& bytes);
/// The SHA-256 of the file at `path`; MapError "map '<path>': ..." when it
/// cannot be read.
std::string file_sha256(const std::string& path);
/// True when `text` is 64 lower-case hex digits (a SHA-256 as sha256_hex and
/// sha256sum write it).
bool is_sha256_hex(const std::string& text);

/// Axis-aligned xy rectangle, world frame, m.
struct Bounds2d {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};

/// The loaded map: the octree as read, the octree of obstacle voxels only
/// (what FCL sees), the fcl::OcTree built on it, and the 2D precomputation
/// used by ObstacleQuery. Immutable after construction; share it between
/// threads freely (each thread uses its own ObstacleQuery).
class ObstacleMap {
 public:
  struct Data;  ///< internal precomputation (src/map_data.hpp)

  ~ObstacleMap();
  ObstacleMap(const ObstacleMap&) = delete;
  ObstacleMap& operator=(const ObstacleMap&) = delete;

  const std::string& source() const;   ///< path it was loaded from, or the name given to make_map
  const MapOptions& options() const;
  double resolution() const;           ///< m, the octree's leaf size

  /// The octree exactly as loaded (floor and all).
  const octomap::OcTree& octree() const;
  /// Occupied voxels that are obstacles of the body only, at leaf resolution,
  /// pruned. This is the tree FCL queries.
  const octomap::OcTree& obstacle_octree() const;
  /// fcl::OcTree<double> over obstacle_octree(). FCL's CollisionObject wants a
  /// non-const pointer: use std::const_pointer_cast; FCL distance/collide do
  /// not modify it.
  std::shared_ptr<const fcl::OcTree<double>> fcl_octree() const;

  std::size_t obstacle_voxels() const;   ///< leaf-resolution obstacle voxels (3D)
  std::size_t obstacle_cells() const;    ///< their distinct xy footprints (2D cells)
  Bounds2d obstacle_bounds() const;      ///< xy bounding box of all obstacle voxels, m

  const Data& data() const { return *data_; }

 private:
  explicit ObstacleMap(std::unique_ptr<Data> data);
  friend struct MapFactory;  // src/obstacle_map.cpp
  std::unique_ptr<Data> data_;
};

/// Loads an OctoMap file: binary ".bt" (OcTree::readBinary format) or full
/// ".ot" (AbstractOcTree::write format); the format is recognized from the
/// file's first line, not its extension. The whole file is read once; when
/// options.sha256 is set its digest must match. Before octomap reads anything
/// the header and the whole node stream are validated (header fields once
/// each with nothing after their value, resolution in [kMinMapResolution,
/// kMaxMapResolution], node bits, depth <= 16, no bytes missing, node count =
/// header size, no byte after the node stream), so a truncated or corrupt
/// file is refused instead of read as garbage; octomap parses the node
/// stream from memory and prints nothing. Throws MapError (see above) for a missing, unreadable,
/// truncated, corrupt, non-OcTree ("ColorOcTree", "OcTreeStamped", ...) or
/// empty map, and for a map with no obstacle voxel above the floor.
/// Throws std::invalid_argument for bad MapOptions.
std::shared_ptr<const ObstacleMap> load_map(const std::string& path, const MapOptions& options = {});

/// Builds the map from an octree in memory (tests, safewalk-mapgen). Same
/// checks as load_map after the read (empty / nothing above the floor).
/// `name` is only used in messages and source().
std::shared_ptr<const ObstacleMap> make_map(const octomap::OcTree& tree, const MapOptions& options = {},
                                            const std::string& name = "<memory>");

/// Finds a map given by name or path. Candidates, first existing wins:
///  1. `name` itself when absolute;
///  2. relative_to_dir / name (the folder of the file that names the map:
///     server config, scenario), when relative_to_dir is not empty;
///  3. the current directory / name;
///  4. the map search path (map_search_path()) / name.
/// A name without extension ("corridor") also tries name.bt then name.ot in
/// each place. A map description (".yaml") is refused with a hint to build
/// it with safewalk-mapgen (the shipped ones are found as <name>.bt in 4.).
/// Returns the path found; throws MapError("map 'name': file not found
/// (looked in: ...)") when none exists.
std::string resolve_map_path(const std::string& name, const std::string& relative_to_dir = "");

/// Where the shipped OctoMaps are: in the build tree <build>/maps (the
/// safewalk_maps target builds them from config/maps/*.yaml); installed, the
/// data directory's maps/ (safewalk::paths::data_dir()).
std::string generated_map_dir();

/// The map search path: generated_map_dir(), then the data directory's
/// maps/ when it is another folder (the source tree's config/maps).
std::vector<std::string> map_search_path();

}  // namespace safewalk::obstacles
