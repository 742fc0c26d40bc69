// Ipopt (an interior-point NLP solver, independent of safewalk::solver) used
// as a reference: each level of a lexicographic problem is the QP
//     minimize ||v||^2  s.t.  lb_k <= A_k x - v <= ub_k,  earlier levels' minimizers
// in the variables (x, v), solved level by level (Algorithm 1).
#pragma once

#include "safewalk/solver/lexls.hpp"

#include <Eigen/Dense>

#include <vector>

namespace safewalk::solver::testing {

struct IpoptCascadeResult {
  bool ok = false;                 ///< every level's Ipopt solve succeeded
  Eigen::VectorXd x;
  std::vector<double> objective;   ///< Ipopt's optimal ||v_k||^2 per problem level
  double time_s = 0.0;             ///< wall time of all Ipopt solves (excluding setup of the data)
};

/// Solves the problem level by level with Ipopt (tol: Ipopt's tolerance).
/// Rows of earlier levels with a violation above fix_tol (relative to the
/// row's scale) or equalities become equalities at their optimal value.
/// With anchor == nullptr, "optimal" is Ipopt's own solution of that level
/// (a fully independent cascade, whose error grows from level to level).
/// With an anchor (another solver's lexicographic optimum), the earlier
/// levels' minimizer sets are taken at the anchor, and Ipopt solves each
/// level independently over them: every level's optimal value is then
/// checked on its own, without the cascade's accumulated error.
IpoptCascadeResult solve_with_ipopt(const Problem& problem, double tol = 1e-12, double fix_tol = 1e-7,
                                    const Eigen::VectorXd* anchor = nullptr);

}  // namespace safewalk::solver::testing
