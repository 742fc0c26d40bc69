// The check shared by the many-level certification tests: a solve agrees
// with the reference (CascadeSolver) on every level's violation norm, to
// norm_tolerance times the problem's scale, and satisfies the optimality
// conditions recomputed from the data (kkt_check.hpp) to kkt_tolerance.
#pragma once

#include "safewalk/solver/lexls.hpp"
#include "support/kkt_check.hpp"
#include "support/random_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace safewalk::solver::testing {

inline void expect_same_optimum(const Problem& pb, const Result& ref, const Result& r, const std::string& what,
                                double norm_tolerance, double kkt_tolerance) {
  ASSERT_EQ(r.info.status, Status::Solved) << what;
  ASSERT_EQ(ref.squared_norm.size(), r.squared_norm.size()) << what;
  const double scale = problem_scale(pb);
  for (std::size_t k = 0; k < ref.squared_norm.size(); ++k)
    EXPECT_NEAR(std::sqrt(ref.squared_norm[k]), std::sqrt(r.squared_norm[k]), norm_tolerance * scale)
        << what << " level " << k;
  EXPECT_LE(kkt_residual(pb, r.x), kkt_tolerance) << what;
}

}  // namespace safewalk::solver::testing
