// No heap allocation in the per-period query after warm-up: operator new and
// the statically linked code's malloc are counted (support/heap_counter.hpp).
#include "heap_counter.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"

#include <gtest/gtest.h>

using namespace safewalk::obstacles;

TEST(obstacles_NoAllocation, HalfspacesAndVerifyAfterWarmUp) {
  auto map = load_map(resolve_map_path("hall"));
  ObstacleQuery q(map);
  // 18 samples passing a pillar (6, 4) closely, so that verify() runs FCL
  Eigen::Vector2d pts[18];
  Halfspace h[18];
  for (int k = 0; k < 18; ++k) pts[k] = Eigen::Vector2d(5.2 + 0.05 * k, 3.1);
  q.halfspaces(pts, 18, h);
  Clearance c = q.verify(pts, 18);  // warm-up
  ASSERT_GE(c.fcl_queries, 1);
  const long allocations = safewalk::test::heap_allocations_during([&] {
    for (int period = 0; period < 10; ++period) {
      for (auto& p : pts) p.x() += 0.01;
      q.halfspaces(pts, 18, h);
      c = q.verify(pts, 18);
    }
  });
  EXPECT_EQ(allocations, 0) << "allocations in 10 periods";
  EXPECT_EQ(c.status, ClearanceStatus::Clear);
  EXPECT_GE(c.fcl_queries, 1);
}

