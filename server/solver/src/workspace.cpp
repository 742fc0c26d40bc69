// Workspace::ensure_capacity: every buffer sized once for the largest problem.
#include "workspace.hpp"

#include <algorithm>

namespace safewalk::solver::detail {

void Workspace::ensure_capacity(int nv, int total_rows, int max_level_rows, int num_levels) {
  if (nv > cap_n || num_levels > cap_levels) {
    cap_levels = std::max(num_levels, cap_levels);
    const std::size_t size = static_cast<std::size_t>(std::max(cap_levels, 1)) * std::max({nv, cap_n, 1});
    mult_row.resize(size);
    mult_val.resize(size);
    mult_count.assign(std::max(cap_levels, 1), 0);
    XL.resize(std::max({nv, cap_n, 1}), std::max(cap_levels, 1));
    cert_begin.resize(std::max(cap_levels, 1));
    bk_mult_row.resize(size);
    bk_mult_val.resize(size);
    bk_mult_count.resize(std::max(cap_levels, 1));
  }
  if (static_cast<int>(repair_guess.rows.size()) < cap_levels ||
      (cap_levels > 0 && static_cast<int>(repair_guess.rows[0].capacity()) < std::max(max_level_rows, cap_level))) {
    const int q = std::max({max_level_rows, cap_level, 1});
    repair_guess.rows.resize(std::max(cap_levels, 1));
    repair_guess.bounds.resize(std::max(cap_levels, 1));
    for (auto& r : repair_guess.rows) r.reserve(q);
    for (auto& b : repair_guess.bounds) b.reserve(q);
    id_guess.rows.resize(std::max(cap_levels, 1));
    id_guess.bounds.resize(std::max(cap_levels, 1));
    for (auto& r : id_guess.rows) r.reserve(q);
    for (auto& b : id_guess.bounds) b.reserve(q);
  }
  if (nv <= cap_n && total_rows <= cap_rows && max_level_rows <= cap_level) return;
  cap_n = std::max(nv, cap_n);
  cap_rows = std::max(total_rows, cap_rows);
  cap_level = std::max(max_level_rows, cap_level);
  const int N = cap_n, R = std::max(cap_rows, 1), Q = std::max(cap_level, 1);
  const int W = std::max({N, R, Q}) + 1;
  lo.resize(R); hi.resize(R); rnorm.resize(R); tol.resize(R); ax.resize(R); ap.resize(R); fixed.resize(R);
  state.resize(R); held.resize(R); row_level.resize(R); rows_t.resize(N, R);
  C.resize(N, R); Z.resize(N, N); AST.resize(N, Q); M.resize(Q, N); T.resize(N, Q);
  tauC.resize(W); tauM.resize(W); tauT.resize(W); norm2.resize(W); orig2.resize(W); work.resize(2 * W + 2);
  permC.resize(W); permM.resize(W); permT.resize(W);
  x.resize(N); p.resize(N); ppart.resize(N); t.resize(W); delta.resize(N); g.resize(N); zproj.resize(N);
  y.resize(W); resS.resize(W); tmp.resize(W);
  widx.resize(R); sidx.resize(Q);
  SR.resize(Q, N); cS.resize(Q); tauS.resize(W); permS.resize(W);
  wqr.reserve(N, R); implied.resize(R);
  sqr.reserve(N, R); sdep.resize(R); didx.resize(R); G.resize(2 * N + 1, N + 1); B.resize(N, R);
  sflag.assign(R, 0); sord.resize(R);
  Ro.resize(N, N); H.resize(N, N); H0.resize(N, N); Hs.resize(N, N); lsu.resize(R); lsl.resize(R);
  co.resize(N); hg.resize(N); hp.resize(N); hr.resize(N); hchg.resize(R); hv.resize(N); hS.resize(N, R);
  idw.resize(R); idws.resize(R);
  bk_state.resize(R); bk_held.resize(R); bk_fixed.resize(R); bk_ax.resize(R); bk_x.resize(N);
  cres.resize(R); cnorm2.resize(W); ctarget.resize(W);
  widx2.resize(R); sidx2.resize(2 * R); NE.resize(N, R); CF.resize(N, R); tauF.resize(W); permF.resize(W);
  cf_row.resize(N); ne_row.resize(R); nn_warm.resize(N); nn_x.resize(R); nn_w.resize(R); nn_state.resize(R); nn_pidx.resize(N);
  nn_z.resize(N); nn_r.resize(N); nn_f.resize(N);
  nn_G.resize(N, N); nn_U.resize(N, N); nn_bp.resize(N); nn_keep.resize(N);
}

}  // namespace safewalk::solver::detail
