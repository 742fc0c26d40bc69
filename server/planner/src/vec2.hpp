// Small helpers on planar vectors shared by the planner's sources.
#pragma once

#include "safewalk/planner/types.hpp"

namespace safewalk::planner {

/// Below this norm a vector has no direction (m, or m/s).
constexpr double kMinDirectionNorm = 1e-9;

/// v / |v|, or `fallback` when v has no direction.
inline Vec2 unit_or(const Vec2& v, const Vec2& fallback) {
  const double n = v.norm();
  return n > kMinDirectionNorm ? Vec2(v / n) : fallback;
}

}  // namespace safewalk::planner
