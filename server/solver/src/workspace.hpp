// The preallocated buffers of LexLsSolver (internal to safewalk::solver). One
// Workspace is sized by ensure_capacity for the largest problem seen (or
// reserved); every solve of a problem no larger works in it without touching
// the heap. Sizes below use
//   N = variables, R = rows of all levels (at least 1), Q = rows of the
//   largest level (at least 1), W = max(N, R, Q) + 1, L = internal levels;
// the rows of all levels are flattened: row gi of level k is
// gi = offset[k] + r, A's rows first, then the simple bounds.
#pragma once

#include "safewalk/solver/lexls.hpp"

#include "updated_qr.hpp"

#include <Eigen/Dense>

#include <cstdint>
#include <vector>

namespace safewalk::solver::detail {

/// Where a row stands in the iteration.
enum class RowState : std::int8_t {
  Free = 0,      ///< both bounds infinite: never a term, never a constraint
  Inactive = 1,  ///< strictly inside (its own level) / hard inequality not in W (earlier levels)
  Lower = 2,     ///< held at lb: in S (its own level) or W (later levels)
  Upper = 3,     ///< held at ub
  Equal = 4,     ///< lb == ub, in S of its own level
  Fixed = 5      ///< earlier level, fixed at its optimal value (equality in W, never leaves)
};

/// The Bound of the active set that a held state reports (Inactive for the others).
inline Bound bound_of_state(RowState s) {
  switch (s) {
    case RowState::Lower: return Bound::Lower;
    case RowState::Upper: return Bound::Upper;
    case RowState::Equal: return Bound::Equality;
    default: return Bound::Inactive;
  }
}

struct Workspace {
  // ---- per-row data (R entries each, flattened over the levels) ----
  Eigen::VectorXd lo;     ///< lower bound of each row (-inf: none)
  Eigen::VectorXd hi;     ///< upper bound of each row (+inf: none)
  Eigen::VectorXd rnorm;  ///< Euclidean norm of each row (1 for a simple bound, lambda for damping)
  Eigen::VectorXd tol;    ///< feasibility tolerance of each row, scaled by its norm and bounds
  Eigen::VectorXd ax;     ///< a_r x at the current iterate
  Eigen::VectorXd ap;     ///< a_r p for the current step p
  Eigen::VectorXd fixed;  ///< value a Fixed row is held at (its level's optimal a_r x)
  std::vector<RowState> state;  ///< each row's state in the iteration
  std::vector<Bound> held;      ///< the bound a held or Fixed row was held at (for the active set)
  std::vector<int> row_level;   ///< level of each row
  Eigen::MatrixXd rows_t;       ///< N x R: every row as a contiguous column (A's rows transposed, then the
                                ///< simple bounds' unit rows), copied once per solve for load_row

  // ---- dense work matrices ----
  Eigen::MatrixXd C;    ///< N x R: certification's held rows of every level (as columns), one pivoted QR
                        ///< continued level by level (columns [0, r): the independent ones so far)
  Eigen::MatrixXd Z;    ///< N x N: certification's null-space basis of the held rows before the last level
  Eigen::MatrixXd AST;  ///< N x Q: the rows of S (as columns), or R^T of a reduced all-equality level (N x N)
  Eigen::MatrixXd M;    ///< Q x N: A_S Z (rows of S in the null space of W), factorized in place
  Eigen::MatrixXd T;    ///< N x Q: second stage of the complete orthogonal decomposition (certification:
                        ///< a level's columns above the block being factorized)
  Eigen::MatrixXd SR;   ///< Q x N: an all-equality level's rows, reduced once to R (upper triangle, N x N)
  Eigen::MatrixXd G;    ///< (2N + 1) x (N + 1): stacked [B; I] of s_solve's dependent rows
  Eigen::MatrixXd B;    ///< N x R: s_solve's B = R^-1 Q1^T A_D (certification: K = R11^-1 R12)

  // ---- Householder coefficients, pivots and norms of the batch QRs (W entries) ----
  Eigen::VectorXd tauC, tauM, tauT, tauS;  ///< reflector coefficients of C, M, T, SR
  Eigen::VectorXi permC, permM, permT, permS;  ///< column permutations of C, M, T, SR
  Eigen::VectorXd norm2;  ///< remaining squared column norms (pivoting)
  Eigen::VectorXd orig2;  ///< original squared column norms (rank decisions)
  Eigen::VectorXd work;   ///< 2W + 2: the QR kernels' scratch

  // ---- vectors of the iteration ----
  Eigen::VectorXd x;      ///< N: the iterate
  Eigen::VectorXd p;      ///< N: the step (certification: its point)
  Eigen::VectorXd ppart;  ///< N: the particular step onto W's targets (certification: level 1's point)
  Eigen::VectorXd delta;  ///< N: the least-squares step in the null space of W
  Eigen::VectorXd g;      ///< N: gradient of the level's least squares
  Eigen::VectorXd zproj;  ///< N: a row projected on the null space of W (the ratio test's independence test)
  Eigen::VectorXd t;      ///< W: targets of the least-squares system (rows of S)
  Eigen::VectorXd y;      ///< W: multipliers of W / the triangular solves' right-hand side
  Eigen::VectorXd resS;   ///< W: residuals of S (also the condition estimate's scratch)
  Eigen::VectorXd tmp;    ///< W: one row of a level (load_row)
  Eigen::VectorXd cS;     ///< Q: Q^T b of an all-equality level reduced to SR
  std::vector<int> widx;  ///< R: row indices (held columns during a W repair; candidate rows; line-search rows)
  std::vector<int> sidx;  ///< Q: the rows of S this iteration, in row order

  // ---- factorizations kept from iteration to iteration ----
  UpdatedQR wqr;               ///< W^T (rows of earlier levels): fixed rows first, then held rows
  std::vector<char> implied;   ///< R: Fixed row dependent on the other fixed rows (not a column of wqr)
  UpdatedQR sqr;               ///< the independent rows of S of a level without W
  std::vector<char> sdep;      ///< R: row of S that depends on sqr's rows
  std::vector<int> didx;       ///< R: those dependent rows, this iteration
  std::vector<char> sflag;     ///< R: row in S this iteration (all 0 between calls)
  std::vector<int> sord;       ///< R: row -> its index in sidx

  // ---- identification phase ----
  Eigen::MatrixXd Ro;   ///< N x N: the last level's equalities reduced to R (upper triangle)
  Eigen::MatrixXd H;    ///< N x N: generalized Hessian, then its Cholesky factor (lower triangle)
  Eigen::MatrixXd H0;   ///< N x N: eps Ro^T Ro (lower triangle)
  Eigen::MatrixXd Hs;   ///< N x N: certification's I + K^T K
  Eigen::MatrixXd hS;   ///< N x R: the identification phase's rows of S, times sqrt(w) (Hessian H0 + hS hS^T)
  std::vector<int> hchg;  ///< R: rows that entered (gi + 1) or left (-(gi + 1)) S at this Newton step
  Eigen::VectorXd hv;     ///< N: a row scaled by the square root of its weight (the factor's update)
  Eigen::VectorXd idw;    ///< R: the weight in F of each constraint level's row (its level's w_k)
  Eigen::VectorXd idws;   ///< R: its square root
  Eigen::VectorXd lsu;  ///< R: the line search's breakpoints at the upper bounds
  Eigen::VectorXd lsl;  ///< R: the line search's breakpoints at the lower bounds
  Eigen::VectorXd co;   ///< N: Q^T b of the reduced last level (Ro x = co)
  Eigen::VectorXd hg;   ///< N: gradient of the weighted function (certification: level 2's)
  Eigen::VectorXd hp;   ///< N: Newton direction (certification: the multipliers)
  Eigen::VectorXd hr;   ///< N: Ro x - co, Ro p (certification: the stationarity residual)
  ActiveSet id_guess;   ///< L levels, Q rows reserved each: the phase's active set, handed to the cascade

  // ---- certification of a candidate active set (any number of levels) ----
  Eigen::MatrixXd XL;            ///< N x L: the candidate's point after each level (the repair's start points)
  Eigen::VectorXd cres;          ///< R: residual a x - b of each held row at its level's point
  Eigen::VectorXd cnorm2;        ///< W: squared norms of a level's held rows (the rank test's reference)
  Eigen::VectorXd ctarget;       ///< W: targets b - a x of a level's held rows, in row order
  std::vector<int> cert_begin;   ///< L: columns of C (W's independent rows) before each level
  std::vector<int> widx2;        ///< R: the rows of a level's multipliers
  std::vector<int> sidx2;        ///< R: a level's fixed rows entering the cone test's CF
  Eigen::MatrixXd CF;            ///< N x R: the cone test's QR of the fixed rows' transposes, continued level by level
  Eigen::VectorXd tauF;          ///< W: CF's reflector coefficients
  Eigen::VectorXi permF;         ///< W: CF's column permutations (per level's block)
  std::vector<int> cf_row;       ///< N: the row of each independent column of CF
  Eigen::MatrixXd NE;            ///< N x R: the cone test's rows at a bound, signed, off the fixed rows (Q_F^T s a)
  std::vector<int> ne_row;       ///< R: the row of each column of NE
  std::vector<int> nn_warm;      ///< N: the last nonnegative least squares' passive columns (the next one's start)
  Eigen::VectorXd nn_x;          ///< R: the nonnegative least squares' solution
  Eigen::VectorXd nn_w;          ///< R: its gradient E^T r
  std::vector<char> nn_state;    ///< R: its columns at zero (0), passive (1), dependent (2)
  std::vector<int> nn_pidx;      ///< N: its passive columns
  Eigen::VectorXd nn_z, nn_r, nn_f;  ///< N: its trial point (and correction), residual, right-hand side
  Eigen::MatrixXd nn_G, nn_U;    ///< N x N: the passive columns' Gram matrix (upper part) and its Cholesky factor U
  Eigen::VectorXd nn_bp;         ///< N: E_P^T f of the passive columns
  std::vector<int> nn_keep;      ///< N: the passive positions kept after columns leave

  // ---- the repair's re-certification (recertify): the candidate it tries, and
  // the cascade's state it returns to when the pass keeps no further level ----
  ActiveSet repair_guess;             ///< L levels, Q rows reserved each
  std::vector<RowState> bk_state;     ///< R
  std::vector<Bound> bk_held;         ///< R
  Eigen::VectorXd bk_fixed, bk_ax;    ///< R
  Eigen::VectorXd bk_x;               ///< N
  std::vector<int> bk_mult_row;       ///< L x N
  std::vector<double> bk_mult_val;    ///< L x N
  std::vector<int> bk_mult_count;     ///< L

  // ---- multipliers kept for Info's residuals (L x N entries each; level k
  // of a problem of n variables at [k n, k n + mult_count[k])) ----
  std::vector<int> mult_row;     ///< the row of each multiplier level k keeps (a column of W at its optimum)
  std::vector<double> mult_val;  ///< its value mu (g_k + sum mu a_row = 0 at the optimum)
  std::vector<int> mult_count;   ///< L: how many level k keeps

  int cap_n = -1;      ///< N the buffers hold
  int cap_rows = -1;   ///< R the buffers hold
  int cap_level = -1;  ///< Q the buffers hold
  int cap_levels = -1; ///< L the multiplier buffers hold

  /// Sizes every buffer for nv variables, total_rows rows, max_level_rows
  /// rows in the largest level and num_levels levels; a no-op when they fit.
  void ensure_capacity(int nv, int total_rows, int max_level_rows, int num_levels);
};

}  // namespace safewalk::solver::detail
