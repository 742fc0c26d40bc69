// The flattened rows of a problem (prepare) and the active set written back
// from the rows' states (write_active_set).
#include "lexls_impl.hpp"

#include <algorithm>

namespace safewalk::solver {

void LexLsSolver::Impl::prepare(const Problem& pb) {
  problem = &pb;
  n = pb.num_variables;
  const int P = static_cast<int>(pb.levels.size());
  const bool reg = settings.regularization > 0.0;
  num_levels = P + (reg ? 1 : 0);
  offset.resize(num_levels + 1);
  rows_a.resize(num_levels);
  rows_b.resize(num_levels);
  unit.resize(num_levels);
  int total = 0, max_level = 0;
  for (int k = 0; k < num_levels; ++k) {
    offset[k] = total;
    if (k < P) {
      rows_a[k] = static_cast<int>(pb.levels[k].A.rows());
      rows_b[k] = static_cast<int>(pb.levels[k].x_lb.size());
      unit[k] = 1.0;
    } else {
      rows_a[k] = 0;
      rows_b[k] = n;
      unit[k] = settings.regularization;
    }
    total += rows_a[k] + rows_b[k];
    max_level = std::max(max_level, rows_a[k] + rows_b[k]);
  }
  offset[num_levels] = total;
  ensure_capacity(n, total, max_level, num_levels);
  for (int k = 0; k < num_levels; ++k) load_level_bounds(k);
  restart(false);
}

// Every row back to its state after prepare() (Free or Inactive), W empty,
// S's QR kept when keep_s (the probe's, for the cascade after the phase).
// The rows' data (bounds, norms, the contiguous copies) are not touched: no
// step of a solve changes them.
void LexLsSolver::Impl::restart(bool keep_s) {
  for (int k = 0; k < num_levels; ++k) init_level_rows(k);
  for (int k = 0; k < num_levels; ++k) mult_count[k] = 0;
  levels_done = 0;
  wqr.reset(n);
  wf = 0;
  s_current = false;
  if (!keep_s) {
    sqr.reset(n);
    s_level = -1;
  }
}

// lo, hi, rnorm and the contiguous copies (rows_t) of level k's rows (the
// damping level: lambda x = 0).
void LexLsSolver::Impl::load_level_bounds(int k) {
  const int o = offset[k];
  if (rows_b[k] > 0) {
    auto unit_rows = rows_t.block(0, o + rows_a[k], n, rows_b[k]);
    unit_rows.setZero();
    unit_rows.diagonal().setConstant(unit[k]);
  }
  if (k < static_cast<int>(problem->levels.size())) {
    const Level& L = problem->levels[k];
    if (rows_a[k] > 0) {
      lo.segment(o, rows_a[k]) = L.lb;
      hi.segment(o, rows_a[k]) = L.ub;
      rnorm.segment(o, rows_a[k]) = L.A.rowwise().norm();
      rows_t.block(0, o, n, rows_a[k]) = L.A.transpose();
    }
    if (rows_b[k] > 0) {
      lo.segment(o + rows_a[k], rows_b[k]) = L.x_lb;
      hi.segment(o + rows_a[k], rows_b[k]) = L.x_ub;
      rnorm.segment(o + rows_a[k], rows_b[k]).setConstant(1.0);
    }
  } else {
    lo.segment(o, n).setZero();
    hi.segment(o, n).setZero();
    rnorm.segment(o, n).setConstant(unit[k]);
  }
}

// Level k's rows start Free or Inactive, with their tolerance.
void LexLsSolver::Impl::init_level_rows(int k) {
  const int o = offset[k];
  for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
    const int gi = o + r;
    row_level[gi] = k;
    const bool free = lo[gi] == -kInfinity && hi[gi] == kInfinity;
    state[gi] = free ? RowState::Free : RowState::Inactive;
    held[gi] = Bound::Inactive;
    tol[gi] = row_tolerance(settings.feasibility_tolerance, rnorm[gi], lo[gi], hi[gi]);
    implied[gi] = 0;
    sdep[gi] = 0;
  }
}

void LexLsSolver::Impl::write_active_set() {
  const int P = static_cast<int>(problem->levels.size());
  ActiveSet& as = result.active_set;
  as.rows.resize(P);
  as.bounds.resize(P);
  for (int k = 0; k < P; ++k) {
    as.rows[k].resize(rows_a[k]);
    as.bounds[k].resize(rows_b[k]);
    for (int r = 0; r < rows_a[k] + rows_b[k]; ++r) {
      const int gi = offset[k] + r;
      const Bound b = state[gi] == RowState::Fixed ? held[gi] : detail::bound_of_state(state[gi]);
      if (r < rows_a[k]) as.rows[k][r] = b;
      else as.bounds[k][r - rows_a[k]] = b;
    }
  }
}

}  // namespace safewalk::solver
