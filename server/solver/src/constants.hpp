// The constants of LexLsSolver's iteration (internal to safewalk::solver), in
// one place: each with what it is and why it has that value. The user-facing
// tolerances (feasibility, dual, rank, identification weight) are Settings;
// these are the fixed choices of the algorithm around them.
#pragma once

namespace safewalk::solver::detail {

// ---- the level solve (run_level) ----

/// A row whose step component |a p| is at most this times ||a|| ||p|| does not
/// move along the step: it cannot block it (round-off of a p = 0 would give a
/// huge or negative step length). Three orders above the unit round-off.
inline constexpr double kStepNegligible = 1e-13;

/// A held row of an earlier level blocks the step only when its projection
/// on the null space of W exceeds this times rank_tolerance times its norm:
/// ten times the threshold W's insertion uses, so that a row accepted as
/// blocking is then accepted by w_insert's rank test.
inline constexpr double kBlockingIndependenceFactor = 10.0;

/// After more than this many consecutive zero-length steps (a degenerate
/// vertex) the multiplier test uses the smallest-index rule (Bland) instead
/// of the most wrong multiplier, which cannot cycle.
inline constexpr int kBlandAfterZeroSteps = 4;

/// Largest estimated condition number of the R of S's updated QR for which
/// the level without W takes s_solve's fast path; above it the pivoted
/// complete orthogonal decomposition decides the rank. Larger bounds let
/// ill-conditioned S through the fast path, which then returns wrong optima
/// (the closed-loop MPC test fails with 1e8; docs/decisions.md).
inline constexpr double kMaxFastPathCondition = 1e6;

/// Floor of a norm used as a divisor (the condition estimate of a zero R).
inline constexpr double kTinyNorm = 1e-300;

// ---- the driver ----

/// Iterations allowed to the probe of a warm-started first level before the
/// identification phase takes over (a good guess finishes in one or two).
inline constexpr int kProbeIterations = 2;

// ---- certification of a candidate active set ----

/// Relative stationarity residual of both levels that certify() accepts.
inline constexpr double kCertifyTolerance = 1e-9;

/// The round-off a level's violation v = a p - b carries in the certification's
/// scale of its gradient terms, relative to |a| |p| + |b| (the bound of the
/// dot product's round-off is a few eps of it): kViolationRoundoff times
/// kCertifyTolerance is 1e-15. It stands in for the "1 +" floor of a relative
/// test: a level whose violations are round-off is judged on that scale.
inline constexpr double kViolationRoundoff = 1e-6;

/// Iterations of the cone test's nonnegative least squares beyond three per
/// column (Lawson-Hanson terminates in finitely many; this bounds round-off).
inline constexpr int kMaxNnlsExtraIterations = 10;

/// A column of the cone test's nonnegative least squares depends on its
/// passive columns when the part of it orthogonal to them is at most this
/// fraction of its norm. The passive least squares works on the columns'
/// Gram matrix, whose squared remaining norms cancel below sqrt(eps) (1.5e-8)
/// of the column's norm. On the hierarchy of time from its own answer, 1e-6
/// (and 1e-5) certify 50 of 55 periods in one pass, 1e-7 and 1e-8 48: a
/// nearly dependent column admitted into the passive set makes its values
/// inaccurate, and the cone test then fails.
inline constexpr double kNnlsGramDependence = 1e-6;

/// The stationarity residual the cone test (a degenerate level's multipliers
/// with their signs imposed) accepts, as a factor of kCertifyTolerance: the
/// basic multipliers' 1e-9 of the level's own gradient and multiplier terms.
/// A residual the NNLS leaves with no column of positive gradient is a
/// descent direction of the level, not round-off: at 1e-6 of the level's
/// terms (a factor 1000) the planner's Hierarchy 4 facing a wall was
/// certified 1e-5 above a level's optimum; the hierarchy of time from its
/// own answer certifies 31 of 55 periods in one pass at 1e-9 (8.62 M
/// instructions per solve), 50 at 1e-6 with the "1 +" floor (4.32 M;
/// docs/decisions.md).
inline constexpr double kNnlsResidualFactor = 1.0;

/// Certification passes after a repaired level (recertify) in one solve: the
/// candidate of a degenerate hierarchy often fails at two or three levels,
/// each pass costs about one batch factorization per level.
inline constexpr int kMaxRecertifications = 3;

/// Relative balance sum_r a_r v_r of level 1's violations below which the
/// warm start's x is taken to be its active set's answer (guess_is_consistent):
/// looser than kCertifyTolerance, since it only decides whether certifying is
/// worth a factorization.
inline constexpr double kGuessBalance = 1e-6;

// ---- the identification phase (weighted Newton + exact line search) ----

/// Without a guess, the weight of the objective starts at this times its
/// final value: a strongly weighted objective makes short, well-conditioned
/// Newton steps, so a cold solve needs fewer of them.
inline constexpr double kContinuationStart = 1e4;

/// Factor by which the weight decreases from one continuation stage to the next.
inline constexpr double kContinuationFactor = 1e-2;

/// The weight in the phase's F of the constraint levels after the first one
/// of a many-level problem (the first weighs 1, the objective eps, some 1e-6
/// relative: every weight stays >> eps). On the hierarchy of time from the
/// shifted guess (instructions per solve, docs/decisions.md; the cascade
/// then running from the phase's point when a repair kept no level) 1e-3 and 1e-2
/// cost the same (15.96 M), the least of the weights measured whose answers
/// were all optimal (1 for every level 18.5 M, 0.1 17.4 M, 1e-4 18.3 M,
/// geometric 0.5^k 19.2 M; 0.7^k 15.9 M with 2 of 55 answers above the
/// optimum); 1e-2 certifies more of the phase's sets in one pass (11
/// against 4 of 55).
inline constexpr double kLaterLevelWeight = 1e-2;

/// Newton iterations of the phase (over all stages): it only has to name the
/// active set; the cascade verifies or corrects it.
inline constexpr int kMaxNewtonIterations = 30;

/// The generalized Hessian's factor is computed afresh every this many Newton
/// iterations (in between it is updated by the rows entering or leaving S):
/// bounds the round-off the rank-one updates and downdates accumulate. 16
/// against 8: 5.89 against 5.97 M instructions per shifted one-level solve
/// (never within the phase's 30 steps: 5.86).
inline constexpr int kHessianRebuildPeriod = 16;

/// The Cholesky factor of the generalized Hessian is updated by rank-one
/// updates and downdates (O(n^2) each) when at most this many rows entered
/// or left S since the last Newton step; more changes refactorize it (the
/// Hessian H0 + hS hS^T and its Cholesky factor, about 15 updates' worth at
/// n = 40). On the shifted one-level benchmark 4, 8 and 16 give 6.09, 5.98
/// and 5.97 M instructions per solve (refactorized every 8 steps; every
/// solve of the benchmark's run counted; docs/decisions.md).
inline constexpr int kMaxFactorUpdates = 16;

/// A downdate (a row leaving S) has lost the factor when a new pivot is at
/// most this times the old one: the pivot's square has then cancelled by
/// more than 1e-8 (a weight-1 row leaving a direction that only the
/// eps-weighted objective holds), and the factor is recomputed from the
/// Hessian instead.
inline constexpr double kDowndatePivotFloor = 1e-4;

/// A Newton step at most this times (1 + ||x||) with S unchanged is round-off:
/// x minimizes the weighted function.
inline constexpr double kNewtonStepNegligible = 1e-9;

/// A line-search step within this of 1 is a full Newton step (S then stays).
inline constexpr double kFullStepTolerance = 1e-9;

/// The exact line search stops when |phi'| is at most this times |phi'(0)|.
inline constexpr double kLineSearchSlopeTolerance = 1e-13;

/// Newton / bracketing steps of the exact line search (phi' is piecewise
/// linear: a handful of pieces are crossed in practice).
inline constexpr int kMaxLineSearchSteps = 64;

/// Without an upper bracket the line search's trial step grows by this factor.
inline constexpr double kLineSearchExpansion = 2.0;

/// Bisection of the bracket when the Newton step on phi' leaves it.
inline constexpr double kLineSearchBisection = 0.5;

}  // namespace safewalk::solver::detail
