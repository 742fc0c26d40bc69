// safewalk::obstacles::ObstacleQuery — per-period distance work of one planner
// against the static map: separating halfspaces for the predicted CoM samples
// (the linearization of the thesis's appendix C applied to walls), and the
// FCL verification of a plan before it is published.
//
// Geometry: the body is the vertical cylinder of radius QuerySettings::radius
// spanning the map's body band (MapOptions: floor_clearance .. body_height),
// its axis through the CoM's xy. All points and normals are world-frame xy, m.
//
// Exactness: distances come from an exact 2D structure precomputed by the map
// (the xy footprints of the obstacle voxels, boundary cells bucketed on a
// coarse grid, searched ring by ring with an exact stopping bound), equal to
// brute force over the voxels (1e-9 m) and to FCL (cylinder vs fcl::OcTree,
// 1e-5 m) in tests/obstacles. verify() additionally runs FCL itself (see there).
//
// Memory: an ObstacleQuery owns its FCL objects and buffers; after the first
// call with a given count (warm-up) halfspaces() and verify() do not allocate.
// One ObstacleQuery per thread; the map may be shared.
#pragma once

#include "safewalk/obstacles/obstacle_map.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>

namespace safewalk::obstacles {

/// Clearance reported when no obstacle is within QuerySettings::range of any
/// sample (same value as planner::Plan::obstacle_clearance's "none").
constexpr double kNoObstacleClearance = 1e9;

/// How much FCL verify() runs on top of the exact 2D distances (which the
/// tests prove equal to FCL's cylinder-vs-octree distance within 1e-5 m).
enum class FclCheck : std::uint8_t {
  None,     ///< no FCL at run time (~10 us per 18-sample period on the hall)
  Nearest,  ///< FCL distance from the cylinder to the nearest obstacle voxel of the checked samples (~1 us each)
  Octree,   ///< Nearest + FCL against the whole fcl::OcTree, seeded (0.1 .. 0.6 ms per sample on the hall)
};
const char* to_string(FclCheck c);

/// Validated by the ObstacleQuery constructor (std::invalid_argument naming
/// the field, the expected and the actual value).
struct QuerySettings {
  double radius = 0.50;           ///< m, body cylinder radius (obstacle_radius, D_robot); > 0
  double range = 3.0;             ///< m, obstacles farther than this from the axis are ignored; > 0
  FclCheck fcl_check = FclCheck::Octree;  ///< FCL work of verify()
  double verify_margin = 0.0;     ///< m; verify() also runs FCL on every sample whose clearance is below this
  double fcl_tolerance = 1e-4;    ///< m; |FCL - exact 2D| above this counts as a mismatch in verify()
  double contact_tolerance = 1e-6;///< m; verify() reports Contact when clearance < -contact_tolerance
};

/// What one sample sees.
enum class SampleStatus : std::uint8_t {
  NotRun = 0,
  NoObstacleInRange,  ///< nothing within range: the row is not needed (normal/offset zero)
  Clear,              ///< the axis point is outside every obstacle footprint
  OnObstacle,         ///< the axis point lies on an obstacle's boundary (distance 0)
  InsideObstacle,     ///< the axis point lies inside an obstacle footprint
};
const char* to_string(SampleStatus s);

/// Separating halfspace of one CoM sample:  normal^T c >= offset,
/// with offset = normal^T nearest + radius   (appendix C: n^T (c - o) >= R).
///  - Clear: nearest = q, the obstacle point closest to the sample p (xy),
///    distance = |p - q| > 0 (from the axis, NOT minus the radius),
///    normal = (p - q) / |p - q|.
///  - InsideObstacle / OnObstacle: nearest = the closest point of free space
///    to p (the exit point, on an obstacle boundary; = p when on it),
///    distance = -|p - nearest| <= 0 (minus the penetration depth of the
///    axis), and normal, in this order of preference: the caller's fallback
///    normal for that sample when given (e.g. the previous plan's normal),
///    else (nearest - p)/|nearest - p| (towards free space), else (on the
///    boundary) the outward normal of the boundary at p: of the face it lies
///    on, the diagonal at a corner (the cells around p vote: towards the
///    free ones, away from the occupied ones). The row then asks the sample
///    to move out of the obstacle by at least the radius. "On" means within
///    1e-9 m.
///  - NoObstacleInRange: normal = 0, offset = 0, distance = range, nearest = p.
struct Halfspace {
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  double offset = 0.0;                                 ///< m
  Eigen::Vector2d nearest = Eigen::Vector2d::Zero();   ///< m, world xy
  double distance = 0.0;                               ///< m, axis to nearest (signed, see above)
  SampleStatus status = SampleStatus::NotRun;
  bool active() const { return status != SampleStatus::NoObstacleInRange && status != SampleStatus::NotRun; }
};

enum class ClearanceStatus : std::uint8_t {
  NotRun = 0,
  NoObstacleInRange,  ///< no sample has an obstacle within range; clearance = kNoObstacleClearance
  Clear,              ///< every sample's cylinder is free (clearance >= -contact_tolerance)
  Contact,            ///< some sample's cylinder touches or enters an obstacle
};
const char* to_string(ClearanceStatus s);

/// Result of verify().
struct Clearance {
  ClearanceStatus status = ClearanceStatus::NotRun;
  /// min over samples of (signed axis distance - radius), m: the gap between
  /// the body cylinder and the nearest obstacle (negative = overlap);
  /// kNoObstacleClearance when nothing is in range.
  double clearance = kNoObstacleClearance;
  int worst = -1;                 ///< index of the sample with that clearance (-1: none in range)
  double fcl_distance = kNoObstacleClearance;  ///< FCL's cylinder-octree distance at `worst` (<= 0: collision)
  int fcl_queries = 0;            ///< FCL distance queries run by this call
  int fcl_mismatches = 0;         ///< samples where FCL and the exact 2D distance differ by > fcl_tolerance
};

class ObstacleQuery {
 public:
  /// Throws std::invalid_argument when map is null or settings are invalid.
  ObstacleQuery(std::shared_ptr<const ObstacleMap> map, const QuerySettings& settings = {});
  ~ObstacleQuery();
  ObstacleQuery(ObstacleQuery&&) noexcept;
  ObstacleQuery& operator=(ObstacleQuery&&) noexcept;

  const QuerySettings& settings() const;
  const ObstacleMap& map() const;

  /// One halfspace per point: out[i] for points[i], i < count. `fallback_normals`
  /// (optional, count entries, unit or zero) is used only for points on or in
  /// an obstacle (see Halfspace). Throws std::invalid_argument on a non-finite
  /// point or negative count. Exact 2D computation; no FCL, no allocation.
  void halfspaces(const Eigen::Vector2d* points, int count, Halfspace* out,
                  const Eigen::Vector2d* fallback_normals = nullptr);

  /// Signed axis distance of one point (the `distance` of Halfspace, or
  /// `range` when nothing is within range) and its nearest point.
  double distance(const Eigen::Vector2d& point, Eigen::Vector2d* nearest = nullptr) const;

  /// Verifies a plan's CoM samples: the exact clearance of every sample, then
  /// (settings().fcl_check) FCL (fcl::distance of the body cylinder, GJK
  /// solver GST_INDEP) on the worst sample, on every sample whose clearance
  /// is below verify_margin, and with nothing in range on sample 0. For a
  /// sample of exact clearance e:
  ///  - e > fcl_tolerance: [Nearest, Octree] FCL's distance from the cylinder
  ///    to the nearest obstacle voxel must be within fcl_tolerance of e
  ///    (proves FCL's octree distance <= e + tol); [Octree] FCL against the
  ///    whole fcl::OcTree, its DistanceResult seeded with e - fcl_tolerance,
  ///    must find no leaf closer (FCL only visits nodes whose box is closer
  ///    than the seed; proves FCL's octree distance >= e - tol). Together:
  ///    FCL's own octree distance equals e within tol;
  ///  - e <= fcl_tolerance (contact): [Nearest, Octree] FCL against the
  ///    octree must report an overlap (seed fcl_tolerance; FCL stops at the
  ///    first overlap, cheap);
  ///  - nothing in range: [Octree] FCL against the octree must find nothing
  ///    closer than range - radius.
  /// A failed check counts in fcl_mismatches (never seen in the tests); where
  /// FCL finds less clearance its value is kept (the result is the min of
  /// both, conservative). fcl_distance = FCL's value at `worst` (or the exact
  /// one when FCL did not run there).
  /// Cost note (measured, FCL 0.7): FCL inflates every octree node's box to
  /// the cube around its bounding sphere (ConvertBVImpl<AABB, AABB>) before
  /// pruning, so a seeded octree query near a wall still runs GJK on ~100-200
  /// leaves; that is the whole cost of the Octree mode.
  /// Throws like halfspaces(); no allocation after the first call.
  Clearance verify(const Eigen::Vector2d* points, int count);

  /// Plain FCL distance between the body cylinder at `point` and the whole
  /// octree (fresh DistanceResult, no seeding, no reuse): the naive reference
  /// of the benchmark and tests. Returns FCL's min_distance (<= 0 in
  /// collision; kNoObstacleClearance when the tree has no leaf at all);
  /// `nearest_on_map` gets FCL's nearest_points[0] (on the octree), world frame.
  double fcl_distance(const Eigen::Vector2d& point, Eigen::Vector3d* nearest_on_map = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace safewalk::obstacles
