// ObstacleMap: the body-band obstacle tree, the fcl::OcTree and the 2D
// footprint grid (see obstacle_map.hpp for the rules).
#include "map_data.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace safewalk::obstacles {

namespace {

constexpr double kEps = 1e-9;  // m, tolerance of the voxel rules

// Bucket side of the boundary-cell index, m (a few cells; tuned on the hall map).
constexpr double kBucketSize = 0.40;

std::string quote(const std::string& name) { return "map '" + name + "': "; }

void validate_options(const MapOptions& o) {
  auto bad = [](const char* field, const char* expected, double got) {
    std::ostringstream s;
    s << "MapOptions." << field << " must be " << expected << " (got " << got << ")";
    throw std::invalid_argument(s.str());
  };
  if (!std::isfinite(o.floor_height)) bad("floor_height", "finite", o.floor_height);
  if (!std::isfinite(o.floor_clearance)) bad("floor_clearance", "finite", o.floor_clearance);
  if (!std::isfinite(o.body_height) || !(o.body_height > o.floor_clearance))
    bad("body_height", "finite and > floor_clearance", o.body_height);
}

// True when a leaf-resolution voxel with z extent [bottom, top] is an
// obstacle of the body (obstacle_map.hpp).
bool is_body_obstacle(double bottom, double top, const MapOptions& o) {
  if (top <= o.floor_height + kEps) return false;     // floor
  if (top < o.floor_clearance - kEps) return false;   // below the body
  if (bottom > o.body_height + kEps) return false;    // above the body
  return true;
}

// One obstacle column: key of the cell and of one obstacle voxel in it.
struct Column {
  int kx, ky, kz;
  bool operator<(const Column& o) const { return kx != o.kx ? kx < o.kx : ky != o.ky ? ky < o.ky : kz < o.kz; }
  bool same_cell(const Column& o) const { return kx == o.kx && ky == o.ky; }
};

void build_footprint_grid(const std::vector<Column>& cells, const octomap::OcTree& tree, FootprintGrid* g) {
  const double res = tree.getResolution();
  int kx0 = cells.front().kx, kx1 = kx0, ky0 = cells.front().ky, ky1 = ky0;
  for (const auto& c : cells) {
    kx0 = std::min(kx0, c.kx);
    kx1 = std::max(kx1, c.kx);
    ky0 = std::min(ky0, c.ky);
    ky1 = std::max(ky1, c.ky);
  }
  g->res = res;
  g->nx = kx1 - kx0 + 1;
  g->ny = ky1 - ky0 + 1;
  // Lower-left corner of key kx0: octomap's centre minus half a leaf.
  g->x0 = tree.keyToCoord(static_cast<octomap::key_type>(kx0)) - 0.5 * res;
  g->y0 = tree.keyToCoord(static_cast<octomap::key_type>(ky0)) - 0.5 * res;
  g->occupied.assign(static_cast<std::size_t>(g->nx) * g->ny, 0);
  std::vector<double> z(g->occupied.size(), 0.0);
  for (const auto& c : cells) {
    const std::size_t i = static_cast<std::size_t>((c.kx - kx0) + g->nx * (c.ky - ky0));
    g->occupied[i] = 1;
    z[i] = tree.keyToCoord(static_cast<octomap::key_type>(c.kz));
  }

  g->bucket_cells = std::max(1, static_cast<int>(std::lround(kBucketSize / res)));
  g->bucket_size = g->bucket_cells * res;
  g->nbx = (g->nx + g->bucket_cells - 1) / g->bucket_cells;
  g->nby = (g->ny + g->bucket_cells - 1) / g->bucket_cells;
  const std::size_t nb = static_cast<std::size_t>(g->nbx) * g->nby;
  std::vector<int> count(nb, 0);
  auto is_boundary = [g](int i, int j) {
    return g->occupied_at(i, j) && (!g->occupied_at(i - 1, j) || !g->occupied_at(i + 1, j) ||
                                    !g->occupied_at(i, j - 1) || !g->occupied_at(i, j + 1));
  };
  auto bucket_of = [g](int i, int j) {
    return static_cast<std::size_t>(i / g->bucket_cells + g->nbx * (j / g->bucket_cells));
  };
  for (int j = 0; j < g->ny; ++j)
    for (int i = 0; i < g->nx; ++i)
      if (is_boundary(i, j)) ++count[bucket_of(i, j)];
  g->bucket_start.assign(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) g->bucket_start[b + 1] = g->bucket_start[b] + count[b];
  g->squares.resize(static_cast<std::size_t>(g->bucket_start[nb]));
  std::vector<int> fill(g->bucket_start.begin(), g->bucket_start.end() - 1);
  for (int j = 0; j < g->ny; ++j)
    for (int i = 0; i < g->nx; ++i)
      if (is_boundary(i, j))
        g->squares[static_cast<std::size_t>(fill[bucket_of(i, j)]++)] = {
            g->x0 + i * res, g->y0 + j * res, z[static_cast<std::size_t>(i + g->nx * j)]};
}

}  // namespace

ObstacleMap::ObstacleMap(std::unique_ptr<Data> data) : data_(std::move(data)) {}
ObstacleMap::~ObstacleMap() = default;

const std::string& ObstacleMap::source() const { return data_->source; }
const MapOptions& ObstacleMap::options() const { return data_->options; }
double ObstacleMap::resolution() const { return data_->tree->getResolution(); }
const octomap::OcTree& ObstacleMap::octree() const { return *data_->tree; }
const octomap::OcTree& ObstacleMap::obstacle_octree() const { return *data_->obstacle_tree; }
std::shared_ptr<const fcl::OcTree<double>> ObstacleMap::fcl_octree() const { return data_->fcl_tree; }
std::size_t ObstacleMap::obstacle_voxels() const { return data_->obstacle_voxels; }
std::size_t ObstacleMap::obstacle_cells() const { return data_->obstacle_cells; }
Bounds2d ObstacleMap::obstacle_bounds() const { return data_->bounds; }

std::shared_ptr<const ObstacleMap> make_map(const octomap::OcTree& tree, const MapOptions& options,
                                            const std::string& name) {
  validate_options(options);
  return MapFactory::make(std::make_unique<octomap::OcTree>(tree), options, name);
}

// The one place where the precomputation is made; load_map hands over the
// tree it read, make_map a copy.
std::shared_ptr<const ObstacleMap> MapFactory::make(std::unique_ptr<octomap::OcTree> tree, const MapOptions& options,
                                                    const std::string& name) {
  validate_options(options);
  auto data = std::make_unique<ObstacleMap::Data>();
  data->source = name;
  data->options = options;
  const double res = tree->getResolution();
  if (!(res > 0.0) || !std::isfinite(res)) throw MapError(quote(name) + "truncated or corrupt (resolution not positive)");

  // Leaf-resolution obstacle voxels: expand pruned leaves, keep the body band.
  std::vector<octomap::OcTreeKey> keys;
  bool any_occupied = false;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (!tree->isNodeOccupied(*it)) continue;
    any_occupied = true;
    const double size = it.getSize();
    const int n = std::max(1, static_cast<int>(std::lround(size / res)));
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    const double lx = c.x() - 0.5 * size, ly = c.y() - 0.5 * size, lz = c.z() - 0.5 * size;
    for (int kz = 0; kz < n; ++kz) {
      const double bottom = lz + kz * res;
      if (!is_body_obstacle(bottom, bottom + res, options)) continue;
      for (int ky = 0; ky < n; ++ky)
        for (int kx = 0; kx < n; ++kx)
          keys.push_back(tree->coordToKey(lx + (kx + 0.5) * res, ly + (ky + 0.5) * res, bottom + 0.5 * res));
    }
  }
  if (!any_occupied) throw MapError(quote(name) + "empty (no occupied voxels)");
  if (keys.empty()) {
    std::ostringstream s;
    s << quote(name) << "no occupied voxels above the floor (body band z in [" << options.floor_clearance << ", "
      << options.body_height << "] m, floor up to " << options.floor_height << " m)";
    throw MapError(s.str());
  }

  auto obstacle_tree = std::make_shared<octomap::OcTree>(res);
  const float occupied_log_odds = obstacle_tree->getClampingThresMaxLog();
  std::vector<Column> cells;
  cells.reserve(keys.size());
  for (const auto& k : keys) {
    obstacle_tree->setNodeValue(k, occupied_log_odds, /*lazy_eval=*/true);
    cells.push_back({k[0], k[1], k[2]});
  }
  obstacle_tree->updateInnerOccupancy();
  obstacle_tree->prune();
  data->obstacle_voxels = keys.size();
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end(), [](const Column& a, const Column& b) { return a.same_cell(b); }),
              cells.end());
  data->obstacle_cells = cells.size();

  build_footprint_grid(cells, *tree, &data->grid);
  const FootprintGrid& g = data->grid;
  data->bounds.min = Eigen::Vector2d(g.x0, g.y0);
  data->bounds.max = Eigen::Vector2d(g.x0 + g.nx * res, g.y0 + g.ny * res);

  data->fcl_tree = std::make_shared<fcl::OcTree<double>>(std::shared_ptr<const octomap::OcTree>(obstacle_tree));
  data->obstacle_tree = std::move(obstacle_tree);
  data->tree = std::move(tree);
  return std::shared_ptr<const ObstacleMap>(new ObstacleMap(std::move(data)));
}

}  // namespace safewalk::obstacles
