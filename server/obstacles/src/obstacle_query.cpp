// ObstacleQuery: exact 2D nearest-obstacle search on the footprint grid, the
// halfspaces built from it, and the FCL verification (obstacle_query.hpp).
#include "safewalk/obstacles/obstacle_query.hpp"

#include "map_data.hpp"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace safewalk::obstacles {

namespace {

constexpr double kOnObstacle = 1e-9;  // m: closer than this counts as on the obstacle

// Distance-squared from p to the axis-aligned square [sx, sx+res] x [sy, sy+res]
// and the closest point of it.
inline double square_distance2(double px, double py, double sx, double sy, double res, double* qx, double* qy) {
  *qx = std::min(std::max(px, sx), sx + res);
  *qy = std::min(std::max(py, sy), sy + res);
  const double dx = px - *qx, dy = py - *qy;
  return dx * dx + dy * dy;
}

// Visits the cells (i, j) of Chebyshev ring k around (ci, cj) clipped to
// [0, ni) x [0, nj) (or unclipped when ni < 0), calling f(i, j).
template <class F>
inline void for_ring(int ci, int cj, int k, int ni, int nj, F&& f) {
  const bool clip = ni >= 0;
  const int j0 = clip ? std::max(cj - k, 0) : cj - k, j1 = clip ? std::min(cj + k, nj - 1) : cj + k;
  for (int j = j0; j <= j1; ++j) {
    if (j == cj - k || j == cj + k) {
      const int i0 = clip ? std::max(ci - k, 0) : ci - k, i1 = clip ? std::min(ci + k, ni - 1) : ci + k;
      for (int i = i0; i <= i1; ++i) f(i, j);
    } else {
      if (!clip || (ci - k >= 0 && ci - k < ni)) f(ci - k, j);
      if (k > 0 && (!clip || (ci + k >= 0 && ci + k < ni))) f(ci + k, j);
    }
  }
}

// Distance from p to the sides of the unit cell it lies in (coordinates in
// cell units), times the cell size: how far p is from leaving its own cell.
inline double margin_in_cell(double fx, double fy, double size) {
  const double ax = fx - std::floor(fx), ay = fy - std::floor(fy);
  return std::min(std::min(ax, 1.0 - ax), std::min(ay, 1.0 - ay)) * size;
}

struct Nearest {
  bool found = false;
  double d2 = 0.0;
  double qx = 0.0, qy = 0.0;  // nearest point
  double sx = 0.0, sy = 0.0;  // lower-left corner of its cell
  double sz = 0.0;            // centre height of an obstacle voxel of that cell (obstacle search only)
};

// Nearest occupied point within `range` of p: exact minimum over the boundary
// cells (the nearest point of a union of squares from an outside point lies on
// its boundary; from an inside point the distance is 0 anyway, found here as
// the boundary of the region at 0 only if p is on it, so callers test
// "inside" first). Rings of buckets stop once their lower bound exceeds the
// best distance found or the range.
Nearest nearest_obstacle(const FootprintGrid& g, double px, double py, double range) {
  Nearest n;
  // Outside the grid's box by more than the range: nothing.
  const double gx1 = g.x0 + g.nx * g.res, gy1 = g.y0 + g.ny * g.res;
  const double ox = std::max(std::max(g.x0 - px, 0.0), px - gx1), oy = std::max(std::max(g.y0 - py, 0.0), py - gy1);
  if (ox * ox + oy * oy > range * range) return n;
  const double fx = (px - g.x0) / g.bucket_size, fy = (py - g.y0) / g.bucket_size;
  const int bx = static_cast<int>(std::floor(fx)), by = static_cast<int>(std::floor(fy));
  const double m0 = margin_in_cell(fx, fy, g.bucket_size);
  double best2 = range * range;
  const int kmax = static_cast<int>(std::ceil(range / g.bucket_size)) + 1;
  for (int k = 0; k <= kmax; ++k) {
    if (k > 0) {
      const double lb = (k - 1) * g.bucket_size + m0;
      if (lb * lb > best2) break;
    }
    for_ring(bx, by, k, g.nbx, g.nby, [&](int i, int j) {
      const std::size_t b = static_cast<std::size_t>(i + g.nbx * j);
      for (int s = g.bucket_start[b], e = g.bucket_start[b + 1]; s < e; ++s) {
        const CellSquare& sq = g.squares[static_cast<std::size_t>(s)];
        double qx, qy;
        const double d2 = square_distance2(px, py, sq.x, sq.y, g.res, &qx, &qy);
        if (d2 < best2 || (!n.found && d2 <= best2)) {
          n.found = true;
          best2 = d2;
          n.d2 = d2;
          n.qx = qx;
          n.qy = qy;
          n.sx = sq.x;
          n.sy = sq.y;
          n.sz = sq.z;
        }
      }
    });
  }
  return n;
}

// Nearest free point to p (free = not an occupied cell; outside the grid is
// free): exact minimum over free cells, rings of cells around p's cell.
Nearest nearest_free(const FootprintGrid& g, double px, double py) {
  Nearest n;
  const double fx = (px - g.x0) / g.res, fy = (py - g.y0) / g.res;
  const int ci = static_cast<int>(std::floor(fx)), cj = static_cast<int>(std::floor(fy));
  const double m0 = margin_in_cell(fx, fy, g.res);
  double best2 = std::numeric_limits<double>::infinity();
  for (int k = 0;; ++k) {
    if (k > 0) {
      const double lb = (k - 1) * g.res + m0;
      if (lb * lb > best2) break;
    }
    for_ring(ci, cj, k, -1, -1, [&](int i, int j) {
      if (g.occupied_at(i, j)) return;
      const double sx = g.x0 + i * g.res, sy = g.y0 + j * g.res;
      double qx, qy;
      const double d2 = square_distance2(px, py, sx, sy, g.res, &qx, &qy);
      if (d2 < best2) {
        n.found = true;
        best2 = d2;
        n.d2 = d2;
        n.qx = qx;
        n.qy = qy;
        n.sx = sx;
        n.sy = sy;
      }
    });
  }
  return n;
}

void check_points(const Eigen::Vector2d* points, int count) {
  if (count < 0) throw std::invalid_argument("ObstacleQuery: count must be >= 0 (got " + std::to_string(count) + ")");
  if (count > 0 && points == nullptr) throw std::invalid_argument("ObstacleQuery: points is null with count > 0");
  for (int i = 0; i < count; ++i)
    if (!points[i].allFinite()) {
      std::ostringstream s;
      s << "ObstacleQuery: point " << i << " must be finite (got " << points[i].x() << ", " << points[i].y() << ")";
      throw std::invalid_argument(s.str());
    }
}

void check_settings(const QuerySettings& s) {
  auto bad = [](const char* field, const char* expected, double got) {
    std::ostringstream m;
    m << "QuerySettings." << field << " must be " << expected << " (got " << got << ")";
    throw std::invalid_argument(m.str());
  };
  if (!(s.radius > 0.0) || !std::isfinite(s.radius)) bad("radius", "finite and > 0", s.radius);
  if (!(s.range > 0.0) || !std::isfinite(s.range)) bad("range", "finite and > 0", s.range);
  if (!std::isfinite(s.verify_margin)) bad("verify_margin", "finite", s.verify_margin);
  if (!(s.fcl_tolerance > 0.0) || !std::isfinite(s.fcl_tolerance)) bad("fcl_tolerance", "finite and > 0", s.fcl_tolerance);
  if (!(s.contact_tolerance >= 0.0) || !std::isfinite(s.contact_tolerance))
    bad("contact_tolerance", "finite and >= 0", s.contact_tolerance);
}

}  // namespace

const char* to_string(SampleStatus s) {
  switch (s) {
    case SampleStatus::NotRun: return "not_run";
    case SampleStatus::NoObstacleInRange: return "no_obstacle_in_range";
    case SampleStatus::Clear: return "clear";
    case SampleStatus::OnObstacle: return "on_obstacle";
    case SampleStatus::InsideObstacle: return "inside_obstacle";
  }
  return "?";
}

const char* to_string(ClearanceStatus s) {
  switch (s) {
    case ClearanceStatus::NotRun: return "not_run";
    case ClearanceStatus::NoObstacleInRange: return "no_obstacle_in_range";
    case ClearanceStatus::Clear: return "clear";
    case ClearanceStatus::Contact: return "contact";
  }
  return "?";
}

const char* to_string(FclCheck c) {
  switch (c) {
    case FclCheck::None: return "none";
    case FclCheck::Nearest: return "nearest";
    case FclCheck::Octree: return "octree";
  }
  return "?";
}

struct ObstacleQuery::Impl {
  std::shared_ptr<const ObstacleMap> map;
  const FootprintGrid* grid = nullptr;
  QuerySettings settings;
  double z_mid = 0.0;  // m, centre of the body band
  fcl::CollisionObjectd cylinder;
  fcl::CollisionObjectd octree;
  fcl::CollisionObjectd voxel;  // one leaf-resolution obstacle voxel (the nearest), for FCL checks
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  std::vector<double> clearance;  // per-sample buffer of verify()

  Impl(std::shared_ptr<const ObstacleMap> m, const QuerySettings& s)
      : map(std::move(m)),
        grid(&map->data().grid),
        settings(s),
        z_mid(0.5 * (map->options().floor_clearance + map->options().body_height)),
        cylinder(std::make_shared<fcl::Cylinderd>(s.radius, map->options().body_height - map->options().floor_clearance)),
        octree(std::const_pointer_cast<fcl::OcTreed>(map->fcl_octree())),
        voxel(std::make_shared<fcl::Boxd>(map->resolution(), map->resolution(), map->resolution())) {
    request.enable_nearest_points = true;
    request.enable_signed_distance = false;
    // FCL's own GJK: the libccd solver allocates two objects per leaf visited.
    request.gjk_solver_type = fcl::GST_INDEP;
  }

  // Signed axis distance (see Halfspace) and the full halfspace of one point;
  // *cell gets the nearest obstacle cell when the point is Clear.
  void halfspace(const Eigen::Vector2d& p, Halfspace* h, const Eigen::Vector2d* fallback,
                 Nearest* cell = nullptr) const {
    const FootprintGrid& g = *grid;
    const double R = settings.radius;
    const int ci = static_cast<int>(std::floor((p.x() - g.x0) / g.res));
    const int cj = static_cast<int>(std::floor((p.y() - g.y0) / g.res));
    const bool in_cell = g.occupied_at(ci, cj);
    Nearest ob;
    if (!in_cell) {
      ob = nearest_obstacle(g, p.x(), p.y(), settings.range);
      if (!ob.found) {
        h->normal.setZero();
        h->offset = 0.0;
        h->nearest = p;
        h->distance = settings.range;
        h->status = SampleStatus::NoObstacleInRange;
        return;
      }
      const double d = std::sqrt(ob.d2);
      if (cell != nullptr) *cell = ob;
      if (d > kOnObstacle) {
        h->nearest = Eigen::Vector2d(ob.qx, ob.qy);
        h->normal = (p - h->nearest) / d;
        h->distance = d;
        h->offset = h->normal.dot(h->nearest) + R;
        h->status = SampleStatus::Clear;
        return;
      }
    }
    // On or in an obstacle: the exit point is the nearest free point.
    const Nearest fr = nearest_free(g, p.x(), p.y());
    const double e = std::sqrt(fr.d2);
    const Eigen::Vector2d exit(fr.qx, fr.qy);
    Eigen::Vector2d n = Eigen::Vector2d::Zero();
    if (fallback != nullptr && fallback->allFinite() && fallback->norm() > 1e-12) {
      n = fallback->normalized();
    } else if (e > kOnObstacle) {
      n = (exit - p) / e;
    } else {
      // On the boundary: the cells around p, probed at p + (+-d, +-d),
      // vote: towards the free ones, away from the occupied ones (an edge
      // gives its normal, a corner the diagonal). A tie (checkerboard) falls
      // back to the direction from the obstacle cell to the free cell.
      const double d = 0.25 * g.res;
      for (int sx = -1; sx <= 1; sx += 2)
        for (int sy = -1; sy <= 1; sy += 2) {
          const int i = static_cast<int>(std::floor((p.x() + sx * d - g.x0) / g.res));
          const int j = static_cast<int>(std::floor((p.y() + sy * d - g.y0) / g.res));
          n += (g.occupied_at(i, j) ? -1.0 : 1.0) * Eigen::Vector2d(sx, sy);
        }
      if (n.squaredNorm() > 0.5) {
        n.normalize();
      } else {
        const Eigen::Vector2d obstacle_centre = in_cell ? Eigen::Vector2d(g.x0 + (ci + 0.5) * g.res, g.y0 + (cj + 0.5) * g.res)
                                                        : Eigen::Vector2d(ob.sx + 0.5 * g.res, ob.sy + 0.5 * g.res);
        const Eigen::Vector2d free_centre(fr.sx + 0.5 * g.res, fr.sy + 0.5 * g.res);
        n = (free_centre - obstacle_centre).normalized();
      }
    }
    h->normal = n;
    h->nearest = exit;
    h->distance = -e;
    h->offset = n.dot(exit) + R;
    h->status = e > kOnObstacle ? SampleStatus::InsideObstacle : SampleStatus::OnObstacle;
  }

  // FCL distance of the cylinder at p against the whole octree; `bound`
  // seeds the pruning (std::numeric_limits<double>::max() = none). Returns
  // true when FCL found an obstacle closer than bound, its distance in *d.
  bool fcl_query(const Eigen::Vector2d& p, double bound, double* d, Eigen::Vector3d* nearest_on_map) {
    cylinder.setTranslation(Eigen::Vector3d(p.x(), p.y(), z_mid));
    result.clear();
    result.min_distance = bound;
    fcl::distance(&cylinder, &octree, request, result);
    *d = result.min_distance;
    if (nearest_on_map != nullptr) *nearest_on_map = result.nearest_points[0];
    return result.o1 != nullptr;
  }

  // FCL distance between the cylinder at p and the obstacle voxel of cell c.
  double fcl_voxel(const Eigen::Vector2d& p, const Nearest& c) {
    cylinder.setTranslation(Eigen::Vector3d(p.x(), p.y(), z_mid));
    const double h = 0.5 * grid->res;
    voxel.setTranslation(Eigen::Vector3d(c.sx + h, c.sy + h, c.sz));
    result.clear();
    fcl::distance(&cylinder, &voxel, request, result);
    return result.min_distance;
  }
};

ObstacleQuery::ObstacleQuery(std::shared_ptr<const ObstacleMap> map, const QuerySettings& settings) {
  if (!map) throw std::invalid_argument("ObstacleQuery: map must not be null");
  check_settings(settings);
  impl_ = std::make_unique<Impl>(std::move(map), settings);
}
ObstacleQuery::~ObstacleQuery() = default;
ObstacleQuery::ObstacleQuery(ObstacleQuery&&) noexcept = default;
ObstacleQuery& ObstacleQuery::operator=(ObstacleQuery&&) noexcept = default;

const QuerySettings& ObstacleQuery::settings() const { return impl_->settings; }
const ObstacleMap& ObstacleQuery::map() const { return *impl_->map; }

void ObstacleQuery::halfspaces(const Eigen::Vector2d* points, int count, Halfspace* out,
                               const Eigen::Vector2d* fallback_normals) {
  check_points(points, count);
  if (count > 0 && out == nullptr) throw std::invalid_argument("ObstacleQuery::halfspaces: out is null with count > 0");
  for (int i = 0; i < count; ++i) impl_->halfspace(points[i], &out[i], fallback_normals ? &fallback_normals[i] : nullptr);
}

double ObstacleQuery::distance(const Eigen::Vector2d& point, Eigen::Vector2d* nearest) const {
  check_points(&point, 1);
  Halfspace h;
  impl_->halfspace(point, &h, nullptr);
  if (nearest != nullptr) *nearest = h.nearest;
  return h.distance;
}

Clearance ObstacleQuery::verify(const Eigen::Vector2d* points, int count) {
  check_points(points, count);
  Impl& m = *impl_;
  const QuerySettings& s = m.settings;
  if (m.clearance.size() < static_cast<std::size_t>(count)) m.clearance.resize(static_cast<std::size_t>(count));
  Clearance c;
  Halfspace h;
  for (int i = 0; i < count; ++i) {
    m.halfspace(points[i], &h, nullptr);
    const bool in_range = h.status != SampleStatus::NoObstacleInRange;
    m.clearance[static_cast<std::size_t>(i)] = in_range ? h.distance - s.radius : kNoObstacleClearance;
    if (in_range && (c.worst < 0 || h.distance - s.radius < c.clearance)) {
      c.worst = i;
      c.clearance = h.distance - s.radius;
    }
  }
  // FCL on the worst sample and on every sample closer than verify_margin;
  // with nothing in range, on sample 0 against the range. See the header.
  const double tol = s.fcl_tolerance;
  const bool octree = s.fcl_check == FclCheck::Octree;
  c.fcl_distance = c.clearance;
  for (int i = 0; s.fcl_check != FclCheck::None && i < count; ++i) {
    const double exact = m.clearance[static_cast<std::size_t>(i)];
    const bool none = c.worst < 0;
    if (!(i == c.worst || exact < s.verify_margin || (none && i == 0))) continue;
    double f = exact;
    bool agrees = true;
    if (none) {
      // nothing within range: FCL must find nothing closer than range - radius
      if (!octree) continue;
      agrees = !m.fcl_query(points[i], s.range - s.radius - tol, &f, nullptr);
      ++c.fcl_queries;
    } else if (exact > tol) {
      // upper bound: FCL's distance to the nearest obstacle voxel ...
      Halfspace nearest_half;
      Nearest cell;
      m.halfspace(points[i], &nearest_half, nullptr, &cell);
      f = m.fcl_voxel(points[i], cell);
      ++c.fcl_queries;
      agrees = std::abs(f - exact) <= tol;
      // ... lower bound: FCL finds no octree leaf closer than exact - tol
      if (octree) {
        double closer = 0.0;
        if (m.fcl_query(points[i], exact - tol, &closer, nullptr)) {
          agrees = false;
          f = closer;
        }
        ++c.fcl_queries;
      }
    } else {
      // contact: FCL finds an overlapping leaf at once (its search stops at the first)
      const bool found = m.fcl_query(points[i], tol, &f, nullptr);
      ++c.fcl_queries;
      agrees = found && f <= tol;
      if (!found) f = exact;
    }
    if (i == c.worst) c.fcl_distance = f;
    if (agrees) continue;
    ++c.fcl_mismatches;
    if (f < exact - tol) {  // FCL sees less clearance: keep it (conservative)
      m.clearance[static_cast<std::size_t>(i)] = f;
      if (c.worst < 0 || f < c.clearance) {
        c.worst = i;
        c.clearance = f;
        c.fcl_distance = f;
      }
    }
  }
  if (c.worst < 0)
    c.status = ClearanceStatus::NoObstacleInRange;
  else
    c.status = c.clearance < -s.contact_tolerance ? ClearanceStatus::Contact : ClearanceStatus::Clear;
  return c;
}

double ObstacleQuery::fcl_distance(const Eigen::Vector2d& point, Eigen::Vector3d* nearest_on_map) {
  check_points(&point, 1);
  double d = 0.0;
  if (!impl_->fcl_query(point, std::numeric_limits<double>::max(), &d, nearest_on_map)) return kNoObstacleClearance;
  return d;
}

}  // namespace safewalk::obstacles
