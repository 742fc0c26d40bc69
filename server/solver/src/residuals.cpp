// Info's residuals of the returned point (defined in lexls.hpp, Info):
// recomputed from the data at x, with the multipliers the solve found for
// each level (kept by store_multipliers / accept_certified). No allocation:
// the Workspace's vectors serve.
#include "lexls_impl.hpp"

#include <algorithm>

namespace safewalk::solver {

void LexLsSolver::Impl::compute_residuals() {
  for (int k = 0; k < num_levels; ++k) level_product(k, x, ax);
  result.info.primal_residual = primal_residual();
  double kkt = 0.0;
  for (int k = 0; k < num_levels; ++k) kkt = std::max(kkt, level_kkt_residual(k));
  result.info.kkt_residual = kkt;
}

// Row gi's value divided by its norm (a zero row: the value itself).
double LexLsSolver::Impl::per_row_norm(int gi, double value) const {
  return rnorm[gi] > 0.0 ? value / rnorm[gi] : value;
}

// The largest violation (per row norm) of what the finished levels impose on
// x: rows they satisfy stay within their bounds, rows they fix keep their value.
double LexLsSolver::Impl::primal_residual() const {
  double worst = 0.0;
  for (int gi = 0; gi < offset[levels_done]; ++gi) {
    if (state[gi] == RowState::Free) continue;
    const double e = state[gi] == RowState::Fixed ? ax[gi] - fixed[gi] : residual_at(gi, ax[gi]);
    worst = std::max(worst, per_row_norm(gi, std::abs(e)));
  }
  return worst;
}

// Level k's KKT residual at x (ax): stationarity ||g_k + sum_j mu_j a_j|| of
// its gradient g_k = sum_r v_r a_r and the multipliers mu_j of the rows it
// held, the wrong signs of the multipliers of rows held at a bound (not
// fixed), and their complementarity (multiplier times distance to the
// bound), each relative to the level's scale 1 + sum_r |v_r| ||a_r||.
double LexLsSolver::Impl::level_kkt_residual(int k) {
  // v_k into t (free rows: 0), g_k = A_k^T v_k (+ the simple-bound rows' unit v)
  const int o = offset[k], ma = rows_a[k], mb = rows_b[k];
  double scale = 1.0;
  for (int r = 0; r < ma + mb; ++r) {
    const double v = residual_at(o + r, ax[o + r]);
    t[r] = v;
    scale += std::abs(v) * rnorm[o + r];
  }
  auto gk = g.head(n);
  if (ma > 0)
    gk.noalias() = problem->levels[k].A.transpose() * t.head(ma);
  else
    gk.setZero();
  if (mb > 0) gk += unit[k] * t.segment(ma, mb);
  double worst = 0.0;
  const int* rows = mult_row.data() + static_cast<std::size_t>(k) * n;
  const double* vals = mult_val.data() + static_cast<std::size_t>(k) * n;
  for (int j = 0; j < mult_count[k]; ++j) {
    const int gi = rows[j];
    const double mu = vals[j];
    load_row(gi, tmp.data());
    gk += mu * tmp.head(n);
    if (state[gi] == RowState::Fixed) continue;  // a free multiplier
    // held at a bound: mu >= 0 at the upper one, <= 0 at the lower one
    const bool upper = held[gi] == Bound::Upper;
    const double b = upper ? hi[gi] : lo[gi];
    const double wrong = std::max(0.0, upper ? -mu : mu) * rnorm[gi] / scale;
    const double row_scale = std::max(1.0, rnorm[gi] + std::abs(b));
    const double complementarity = std::abs(mu) * rnorm[gi] / scale * std::abs(ax[gi] - b) / row_scale;
    worst = std::max({worst, wrong, complementarity});
  }
  return std::max(worst, gk.norm() / scale);
}

// Level k's multipliers at its optimum, kept for Info's KKT residual:
// computed here from the level's final S and W (one triangular solve), so
// they never depend on what the multiplier test left in y.
void LexLsSolver::Impl::store_multipliers(int k, int q, int rank, bool reduced) {
  mult_count[k] = 0;
  if (rank == 0 || q == 0) return;  // no W, or a zero gradient (S empty)
  w_multipliers(q, rank, reduced);
  int* rows = mult_row.data() + static_cast<std::size_t>(k) * n;
  double* vals = mult_val.data() + static_cast<std::size_t>(k) * n;
  for (int j = 0; j < rank; ++j) {
    rows[j] = wqr.id(j);
    vals[j] = y[j];
  }
  mult_count[k] = rank;
}

}  // namespace safewalk::solver
