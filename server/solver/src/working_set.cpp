// The working sets and their factorizations, kept up to date from iteration
// to iteration:
//   W = the working rows of earlier levels, as an updated QR of their
//       transposes (wqr: fixed rows first, wf of them, then held rows); the
//       null-space basis Z is the last n - rank columns of its Q. Kept from
//       level to level of one solve.
//   S = the held rows of a level without W (Z = I): the updated QR of its
//       independent rows (sqr); rows that depend on them are kept apart (sdep).
#include "lexls_impl.hpp"

#include <utility>

namespace safewalk::solver {

void LexLsSolver::Impl::w_delete(int pos) {
  wqr.erase(pos);
  if (pos < wf) --wf;
}

// Inserts row gi as column pos. The columns that then depend on the columns
// before them leave: the new one (returns false), later held rows (dropped:
// the repair) or later fixed rows (implied by the others).
bool LexLsSolver::Impl::w_insert(int gi, int pos, bool fixed_row) {
  if (wqr.size() == n) {
    // Full rank: a held row depends on the columns; a fixed row may not
    // depend on the fixed ones alone.
    if (!fixed_row || wf == n) return false;
    return w_insert_fixed_at_full_rank(gi);
  }
  load_row(gi, tmp.data());
  wqr.insert(tmp.data(), gi, pos);
  if (fixed_row) ++wf;
  if (std::abs(wqr.diagonal(pos)) <= settings.rank_tolerance * rnorm[gi]) {
    w_delete(pos);
    return false;
  }
  w_drop_dependent_after(pos);
  return true;
}

// A fixed row into a full-rank W: the held columns go out, the row goes in,
// and they come back (those that now depend leave).
bool LexLsSolver::Impl::w_insert_fixed_at_full_rank(int gi) {
  int nh = 0;
  for (int j = wf; j < wqr.size(); ++j) widx[nh++] = wqr.id(j);
  while (wqr.size() > wf) w_delete(wqr.size() - 1);
  const bool ok = w_insert(gi, wf, true);
  for (int i = 0; i < nh; ++i)
    if (!w_insert(widx[i], wqr.size(), false)) {
      state[widx[i]] = RowState::Inactive;
      ++result.info.deactivations;
    }
  return ok;
}

// The columns after pos that depend on the ones before them leave W.
void LexLsSolver::Impl::w_drop_dependent_after(int pos) {
  for (int j = pos + 1; j < wqr.size();) {
    const int gj = wqr.id(j);
    if (std::abs(wqr.diagonal(j)) > settings.rank_tolerance * rnorm[gj]) {
      ++j;
      continue;
    }
    w_delete(j);
    if (state[gj] == RowState::Fixed) {
      implied[gj] = 1;
    } else {
      state[gj] = RowState::Inactive;
      ++result.info.deactivations;
    }
  }
}

// The first level that fixed nothing (every row of S held at its bound
// with zero violation: a feasible level, e.g. a walk with nobody near)
// hands its QR of S over as the QR of W: the same rows, factorized by the
// same rank test, and well conditioned (s_solve's estimate, else its fast
// path is not taken). Saves refactorizing them row by row. False when
// anything differs; then w_sync builds W.
bool LexLsSolver::Impl::adopt_s_as_w(int first_k) {
  if (first_k == 0 || wqr.size() != 0 || !s_current || s_level != row_level[first_k - 1]) return false;
  int held_rows = 0;
  for (int gi = 0; gi < first_k; ++gi) {
    const RowState s = state[gi];
    if (s == RowState::Fixed || s == RowState::Equal || sdep[gi]) return false;
    if (s == RowState::Lower || s == RowState::Upper) {
      if (sqr.position(gi) < 0) return false;
      ++held_rows;
    }
  }
  if (held_rows != sqr.size()) return false;
  std::swap(wqr, sqr);
  sqr.reset(n);
  s_level = -1;
  s_current = false;
  return true;
}

// Brings the factorization up to date with the rows of levels < k that a
// finished level fixed or left held.
void LexLsSolver::Impl::w_sync(int first_k) {
  for (int gi = 0; gi < first_k; ++gi)
    if (state[gi] == RowState::Fixed && wqr.position(gi) < 0 && !implied[gi] && !w_insert(gi, wf, true))
      implied[gi] = 1;
  for (int gi = 0; gi < first_k; ++gi)
    if ((state[gi] == RowState::Lower || state[gi] == RowState::Upper) && wqr.position(gi) < 0 &&
        !w_insert(gi, wqr.size(), false)) {
      state[gi] = RowState::Inactive;
      ++result.info.deactivations;
    }
}

// Brings sqr up to date with this iteration's S of level k (the q rows of
// sidx, loaded as the columns of AST): rows that left S leave it, dependent
// rows that have become independent enter it, then the new rows (those that
// depend on its rows are marked in sdep).
void LexLsSolver::Impl::s_sync(int k, int q) {
  if (s_level != k) {
    sqr.reset(n);
    for (int gi = offset[k]; gi < offset[k + 1]; ++gi) sdep[gi] = 0;
    s_level = k;
  }
  for (int i = 0; i < q; ++i) {
    sflag[sidx[i]] = 1;
    sord[sidx[i]] = i;
  }
  // Rows that left S.
  bool erased = false;
  for (int j = sqr.size() - 1; j >= 0; --j)
    if (!sflag[sqr.id(j)]) {
      sqr.erase(j);
      erased = true;
    }
  for (int gi = offset[k]; gi < offset[k + 1]; ++gi)
    if (sdep[gi] && !sflag[gi]) sdep[gi] = 0;
  // Dependent rows may have become independent; then the new rows.
  if (erased)
    for (int i = 0; i < q; ++i)
      if (sdep[sidx[i]] && s_try_insert(sidx[i])) sdep[sidx[i]] = 0;
  for (int i = 0; i < q; ++i) {
    const int gi = sidx[i];
    if (sqr.position(gi) < 0 && !sdep[gi] && !s_try_insert(gi)) sdep[gi] = 1;
  }
  for (int i = 0; i < q; ++i) sflag[sidx[i]] = 0;
}

// Row gi of S (column sord[gi] of AST) into sqr; false (and left out) when it
// depends on sqr's rows or sqr is full.
bool LexLsSolver::Impl::s_try_insert(int gi) {
  if (sqr.size() == n) return false;
  const int j = sqr.size();
  sqr.insert(AST.col(sord[gi]).data(), gi, j);
  if (std::abs(sqr.diagonal(j)) > settings.rank_tolerance * rnorm[gi]) return true;
  sqr.erase(j);
  return false;
}

}  // namespace safewalk::solver
