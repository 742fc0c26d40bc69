// Distances against brute force over the occupied voxels, FCL's own answer,
// the halfspaces' separation, verify().
#include "oracle.hpp"

#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include <random>

using namespace safewalk::obstacles;

namespace {

constexpr double kR = 0.5;        // body radius
constexpr double kExact = 1e-9;   // m: the 2D structure vs brute force (same formula, exact)
constexpr double kFcl = 1e-5;     // m: FCL's GJK (libccd) vs brute force

struct Case {
  unsigned seed;
  double res;
};

class obstacles_RandomMaps : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    tree_ = oracle::random_map(GetParam().seed, GetParam().res);
    map_ = make_map(*tree_, MapOptions{}, "random");
    boxes_ = oracle::obstacle_boxes(*tree_);
    ASSERT_FALSE(boxes_.empty());
  }
  // Poses: uniform over the map and beyond its edge, plus points close to
  // obstacle faces and corners (where mistakes would hide).
  std::vector<Eigen::Vector2d> poses(int uniform, int near) {
    std::mt19937 rng(GetParam().seed * 7919u + 1u);
    std::uniform_real_distribution<double> ux(-1.5, 13.5), uy(-1.5, 9.5), uo(-0.7, 0.7);
    std::vector<Eigen::Vector2d> p;
    for (int i = 0; i < uniform; ++i) p.emplace_back(ux(rng), uy(rng));
    for (int i = 0; i < near; ++i) {
      const auto& b = boxes_[rng() % boxes_.size()];
      const double cx = (rng() % 2) ? b.x0 : b.x1, cy = (rng() % 2) ? b.y0 : b.y1;
      p.emplace_back(cx + uo(rng), cy + uo(rng));
    }
    return p;
  }
  std::unique_ptr<octomap::OcTree> tree_;
  std::shared_ptr<const ObstacleMap> map_;
  std::vector<oracle::VoxelBox> boxes_;
};

TEST_P(obstacles_RandomMaps, ExactDistanceEqualsBruteForce) {
  QuerySettings s;
  s.range = 3.0;
  ObstacleQuery q(map_, s);
  int in_range = 0, inside = 0;
  for (const auto& p : poses(1500, 1500)) {
    const double brute = oracle::brute_distance(boxes_, p);
    Eigen::Vector2d nearest;
    const double d = q.distance(p, &nearest);
    if (brute > s.range) {
      EXPECT_DOUBLE_EQ(d, s.range) << p.transpose();
      continue;
    }
    ++in_range;
    if (brute == 0.0) {
      ++inside;
      EXPECT_LE(d, 0.0) << p.transpose();
      // the exit point is free space on an obstacle boundary
      EXPECT_FALSE(oracle::strictly_inside(boxes_, nearest)) << p.transpose();
      EXPECT_NEAR(oracle::brute_distance(boxes_, nearest), 0.0, kExact);
      EXPECT_NEAR((nearest - p).norm(), -d, kExact);
    } else {
      EXPECT_NEAR(d, brute, kExact) << p.transpose();
      EXPECT_NEAR((nearest - p).norm(), brute, kExact);
      EXPECT_NEAR(oracle::brute_distance(boxes_, nearest), 0.0, kExact);  // nearest lies on an obstacle
    }
  }
  EXPECT_GT(in_range, 1500);
  EXPECT_GT(inside, 50);
}

TEST_P(obstacles_RandomMaps, FclDistanceEqualsBruteForce) {
  ObstacleQuery q(map_, QuerySettings{});
  const std::vector<Eigen::Vector2d> p = poses(25, 25);
  for (const auto& x : p) {
    const double brute = oracle::brute_distance(boxes_, x);
    Eigen::Vector3d on_map;
    const double f = q.fcl_distance(x, &on_map);
    if (brute > kR + 1e-6) {
      EXPECT_NEAR(f, brute - kR, kFcl) << x.transpose();
      // nearest_points[0] lies on the octree: on an obstacle voxel, in the band
      EXPECT_NEAR(oracle::brute_distance(boxes_, on_map.head<2>()), 0.0, kFcl) << x.transpose();
      EXPECT_NEAR((on_map.head<2>() - x).norm(), brute, kFcl);
      EXPECT_GE(on_map.z(), 0.05 - kFcl);
      EXPECT_LE(on_map.z(), 1.5 + kFcl);
    } else if (brute < kR - 1e-6) {
      EXPECT_LE(f, 0.0) << "FCL must report the overlap at " << x.transpose();
    }
  }
}

TEST_P(obstacles_RandomMaps, HalfspacesSeparate) {
  ObstacleQuery q(map_, QuerySettings{});
  const std::vector<Eigen::Vector2d> p = poses(1000, 1000);
  std::vector<Halfspace> h(p.size());
  q.halfspaces(p.data(), static_cast<int>(p.size()), h.data());
  int clear = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double brute = oracle::brute_distance(boxes_, p[i]);
    if (brute > 3.0) {
      EXPECT_EQ(h[i].status, SampleStatus::NoObstacleInRange);
      EXPECT_FALSE(h[i].active());
      continue;
    }
    ASSERT_TRUE(h[i].active());
    EXPECT_NEAR(h[i].normal.norm(), 1.0, 1e-12);
    // The nearest point satisfies the row with equality ...
    EXPECT_NEAR(h[i].normal.dot(h[i].nearest) + kR, h[i].offset, 1e-12);
    if (h[i].status != SampleStatus::Clear) continue;
    ++clear;
    // ... the sample lies at its distance from it (n^T p - offset = d - R) ...
    EXPECT_NEAR(h[i].normal.dot(p[i]) - h[i].offset, brute - kR, kExact);
    // ... the voxel holding the nearest point lies wholly behind the plane
    // through it (a separating plane of that convex voxel) ...
    int which = -1;
    oracle::brute_distance(boxes_, p[i], &which);
    const auto& b = boxes_[static_cast<std::size_t>(which)];
    for (double cx : {b.x0, b.x1})
      for (double cy : {b.y0, b.y1})
        EXPECT_LE(h[i].normal.dot(Eigen::Vector2d(cx, cy) - h[i].nearest), kExact);
    // ... and a point moved to satisfy the row with margin is at least the
    // radius from that voxel (and so is any point satisfying the row).
    const Eigen::Vector2d c = h[i].nearest + (kR + 0.01) * h[i].normal;
    EXPECT_GE(h[i].normal.dot(c), h[i].offset);
    EXPECT_GE(oracle::rect_distance(b, c), kR);
    const Eigen::Vector2d t(-h[i].normal.y(), h[i].normal.x());
    EXPECT_GE(oracle::rect_distance(b, c + 0.7 * t), kR);
  }
  EXPECT_GT(clear, 500);
}

TEST_P(obstacles_RandomMaps, VerifyEqualsBruteForceAndFcl) {
  for (FclCheck mode : {FclCheck::Octree, FclCheck::Nearest, FclCheck::None}) {
    SCOPED_TRACE(to_string(mode));
    QuerySettings settings;
    settings.fcl_check = mode;
    ObstacleQuery q(map_, settings);
    std::mt19937 rng(GetParam().seed);
    std::uniform_real_distribution<double> ux(0.0, 12.0), uy(0.0, 8.0), ua(-3.14159, 3.14159);
    for (int path = 0; path < 20; ++path) {
      // an 18-sample walking path at 0.45 m/s with some sway
      std::vector<Eigen::Vector2d> pts;
      const Eigen::Vector2d start(ux(rng), uy(rng));
      const double a = ua(rng);
      for (int k = 0; k < 18; ++k)
        pts.push_back(start + 0.045 * k * Eigen::Vector2d(std::cos(a), std::sin(a)) +
                      0.04 * std::sin(0.8 * k) * Eigen::Vector2d(-std::sin(a), std::cos(a)));
      const Clearance c = q.verify(pts.data(), static_cast<int>(pts.size()));
      double best = 1e18;
      int worst = -1;
      for (int k = 0; k < 18; ++k) {
        const double d = oracle::brute_distance(boxes_, pts[static_cast<std::size_t>(k)]);
        if (d <= 3.0 && d - kR < best) {
          best = d - kR;
          worst = k;
        }
      }
      EXPECT_EQ(c.fcl_mismatches, 0);
      if (mode == FclCheck::Octree) {
        EXPECT_GE(c.fcl_queries, 1);
      }
      if (mode == FclCheck::None) {
        EXPECT_EQ(c.fcl_queries, 0);
      }
      if (worst < 0) {
        EXPECT_EQ(c.status, ClearanceStatus::NoObstacleInRange);
        EXPECT_EQ(c.clearance, kNoObstacleClearance);
        continue;
      }
      if (best > -kR) {  // axis outside the obstacles: clearance = distance - radius
        EXPECT_EQ(c.worst, worst);
        EXPECT_NEAR(c.clearance, best, kExact);
      } else {  // some axis inside: the deepest one (penetration is not in the oracle)
        ASSERT_GE(c.worst, 0);
        EXPECT_EQ(oracle::brute_distance(boxes_, pts[static_cast<std::size_t>(c.worst)]), 0.0);
        EXPECT_LE(c.clearance, -kR);
      }
      EXPECT_EQ(c.status, best < -1e-6 ? ClearanceStatus::Contact : ClearanceStatus::Clear);
      if (best > 1e-6) {
        EXPECT_NEAR(c.fcl_distance, best, kFcl);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, obstacles_RandomMaps,
                         ::testing::Values(Case{1, 0.05}, Case{2, 0.05}, Case{3, 0.1}, Case{4, 0.1}, Case{5, 0.05}),
                         [](const auto& test_info) { return "seed" + std::to_string(test_info.param.seed); });

// An FCL fact the distance code relies on, checked here: nearest_points[0] is on the octree
// whatever the argument order; clear() is needed before reuse.
TEST(obstacles_FclFacts, NearestPointZeroIsOnTheOctreeInBothOrders) {
  auto tree = std::make_shared<octomap::OcTree>(0.1);
  // a wall x in [2, 2.2], y in [-1, 1], z in [0, 1.5]
  for (double z = 0.05; z < 1.5; z += 0.1)
    for (double y = -0.95; y < 1.0; y += 0.1)
      for (double x = 2.05; x < 2.2; x += 0.1) tree->updateNode(octomap::point3d(x, y, z), true);
  tree->updateInnerOccupancy();
  auto geom = std::make_shared<fcl::OcTreed>(std::shared_ptr<const octomap::OcTree>(tree));
  fcl::CollisionObjectd wall(geom);
  fcl::CollisionObjectd body(std::make_shared<fcl::Cylinderd>(0.5, 1.45));
  body.setTranslation(Eigen::Vector3d(0.0, 0.3, 0.775));
  fcl::DistanceRequestd req;
  req.enable_nearest_points = true;
  for (int order = 0; order < 2; ++order) {
    fcl::DistanceResultd res;
    if (order == 0)
      fcl::distance(&body, &wall, req, res);
    else
      fcl::distance(&wall, &body, req, res);
    EXPECT_NEAR(res.min_distance, 2.0 - 0.5, kFcl);
    EXPECT_NEAR(res.nearest_points[0].x(), 2.0, kFcl) << "order " << order;  // on the wall
    EXPECT_NEAR(res.nearest_points[1].x(), 0.5, kFcl) << "order " << order;  // on the cylinder
  }
  // Without clear(), a farther query keeps the old (smaller) distance.
  fcl::DistanceResultd res;
  fcl::distance(&body, &wall, req, res);
  body.setTranslation(Eigen::Vector3d(-1.0, 0.3, 0.775));
  fcl::distance(&body, &wall, req, res);
  EXPECT_NEAR(res.min_distance, 1.5, kFcl);
  res.clear();
  fcl::distance(&body, &wall, req, res);
  EXPECT_NEAR(res.min_distance, 2.5, kFcl);
}

// The floor is not an obstacle and things above the body are not either.
TEST(obstacles_ObstacleRules, FloorAndOverheadAreIgnored) {
  octomap::OcTree tree(0.05);
  const float occ = tree.getClampingThresMaxLog();
  auto put = [&](double x, double y, double z) { tree.setNodeValue(tree.coordToKey(x, y, z), occ, true); };
  for (double x = -2; x < 2; x += 0.05)
    for (double y = -2; y < 2; y += 0.05) {
      put(x + 0.025, y + 0.025, -0.025);  // floor slab
      put(x + 0.025, y + 0.025, 0.025);   // top at 0.05 = floor_height: floor
      put(x + 0.025, y + 0.025, 1.575);   // bottom at 1.55 > body_height: overhead
    }
  put(1.025, 0.025, 0.075);  // one voxel z in [0.05, 0.1]: an obstacle
  tree.updateInnerOccupancy();
  auto map = make_map(tree);
  EXPECT_EQ(map->obstacle_voxels(), 1u);
  EXPECT_EQ(map->obstacle_cells(), 1u);
  ObstacleQuery q(map);
  EXPECT_NEAR(q.distance(Eigen::Vector2d(0.0, 0.025)), 1.0, 1e-12);
  EXPECT_NEAR(q.fcl_distance(Eigen::Vector2d(0.0, 0.025)), 0.5, kFcl);
}

TEST(obstacles_Halfspaces, InsideAndOnObstaclePointOutwards) {
  octomap::OcTree tree(0.1);
  const float occ = tree.getClampingThresMaxLog();
  // a block x in [0, 1], y in [0, 0.4], z in [0, 1]
  for (double x = 0.05; x < 1.0; x += 0.1)
    for (double y = 0.05; y < 0.4; y += 0.1)
      for (double z = 0.05; z < 1.0; z += 0.1) tree.setNodeValue(tree.coordToKey(x, y, z), occ, true);
  tree.updateInnerOccupancy();
  ObstacleQuery q(make_map(tree));
  const Eigen::Vector2d pts[] = {{0.5, 0.31}, {0.5, 0.4}, {0.5, 0.0}, {1.0, 0.2}, {-0.2, 0.2}};
  Halfspace h[5];
  q.halfspaces(pts, 5, h);
  EXPECT_EQ(h[0].status, SampleStatus::InsideObstacle);
  EXPECT_NEAR(h[0].distance, -0.09, 1e-12);
  EXPECT_NEAR(h[0].normal.y(), 1.0, 1e-12);          // out through the nearest face y = 0.4
  EXPECT_NEAR(h[0].nearest.y(), 0.4, 1e-12);
  EXPECT_NEAR(h[0].offset, 0.4 + 0.5, 1e-12);        // y >= 0.9
  EXPECT_EQ(h[1].status, SampleStatus::OnObstacle);  // on the face y = 0.4
  EXPECT_NEAR(h[1].normal.y(), 1.0, 1e-12);
  EXPECT_EQ(h[2].status, SampleStatus::OnObstacle);  // on the face y = 0
  EXPECT_NEAR(h[2].normal.y(), -1.0, 1e-12);
  EXPECT_EQ(h[3].status, SampleStatus::OnObstacle);  // on the face x = 1
  EXPECT_NEAR(h[3].normal.x(), 1.0, 1e-12);
  EXPECT_EQ(h[4].status, SampleStatus::Clear);
  EXPECT_NEAR(h[4].normal.x(), -1.0, 1e-12);
  EXPECT_NEAR(h[4].distance, 0.2, 1e-12);
  // A caller's fallback normal (the previous plan's) wins for degenerate rows.
  const Eigen::Vector2d fallback[] = {{0.0, -1.0}, {0, 0}, {0, 0}, {0, 0}, {1.0, 0.0}};
  q.halfspaces(pts, 5, h, fallback);
  EXPECT_NEAR(h[0].normal.y(), -1.0, 1e-12);
  EXPECT_NEAR(h[1].normal.y(), 1.0, 1e-12);   // zero fallback: own choice
  EXPECT_NEAR(h[4].normal.x(), -1.0, 1e-12);  // clear rows ignore the fallback
}

TEST(obstacles_Verify, ReportsContactAndFclAgrees) {
  octomap::OcTree tree(0.05);
  const float occ = tree.getClampingThresMaxLog();
  for (double x = 0.025; x < 0.2; x += 0.05)
    for (double y = -2; y < 2; y += 0.05)
      for (double z = 0.025; z < 2.0; z += 0.05) tree.setNodeValue(tree.coordToKey(x, y + 0.025, z), occ, true);
  tree.updateInnerOccupancy();
  ObstacleQuery q(make_map(tree));
  const Eigen::Vector2d far[] = {{-1.0, 0.0}, {-0.8, 0.0}, {-0.7, 0.1}};
  Clearance c = q.verify(far, 3);
  EXPECT_EQ(c.status, ClearanceStatus::Clear);
  EXPECT_EQ(c.worst, 2);
  EXPECT_NEAR(c.clearance, 0.2, 1e-12);
  EXPECT_NEAR(c.fcl_distance, 0.2, kFcl);
  EXPECT_EQ(c.fcl_mismatches, 0);
  const Eigen::Vector2d touching[] = {{-1.0, 0.0}, {-0.3, 0.0}};
  c = q.verify(touching, 2);
  EXPECT_EQ(c.status, ClearanceStatus::Contact);
  EXPECT_EQ(c.worst, 1);
  EXPECT_NEAR(c.clearance, -0.2, 1e-12);
  EXPECT_LE(c.fcl_distance, 0.0);
  EXPECT_EQ(c.fcl_mismatches, 0);
  const Eigen::Vector2d away[] = {{-5.0, 0.0}};
  c = q.verify(away, 1);
  EXPECT_EQ(c.status, ClearanceStatus::NoObstacleInRange);
  EXPECT_EQ(c.worst, -1);
  EXPECT_EQ(c.fcl_mismatches, 0);
}

TEST(obstacles_Misuse, BadArgumentsThrowWithTheValue) {
  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.05, 0.05, 0.55), true);
  auto map = make_map(tree);
  QuerySettings s;
  s.radius = -1.0;
  try {
    ObstacleQuery q(map, s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "QuerySettings.radius must be finite and > 0 (got -1)");
  }
  EXPECT_THROW(ObstacleQuery(nullptr), std::invalid_argument);
  ObstacleQuery q(map);
  const Eigen::Vector2d nan(std::nan(""), 0.0);
  Halfspace h;
  EXPECT_THROW(q.halfspaces(&nan, 1, &h), std::invalid_argument);
  EXPECT_THROW(q.verify(&nan, 1), std::invalid_argument);
  MapOptions o;
  o.body_height = 0.0;
  EXPECT_THROW(make_map(tree, o), std::invalid_argument);
}

}  // namespace
