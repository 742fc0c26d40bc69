// No heap allocation in the per-period query after warm-up: the global
// operator new of this test binary counts allocations.
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/obstacles/obstacle_query.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
  const long before = g_allocations.load();
  for (int period = 0; period < 10; ++period) {
    for (auto& p : pts) p.x() += 0.01;
    q.halfspaces(pts, 18, h);
    c = q.verify(pts, 18);
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "allocations in 10 periods";
  EXPECT_EQ(c.status, ClearanceStatus::Clear);
  EXPECT_GE(c.fcl_queries, 1);
}

