// One hierarchy's problem, its solver and its warm-start memory.
//
// The memory is the active set of the hierarchy's last solve, kept per row
// tag (sample, kind, slot) rather than per row position, and its solution x.
// The next solve starts from them shifted by the samples and the steps
// elapsed since (a hierarchy may sit unused for periods while another one
// plans): the row of sample i takes the state of the remembered row of sample
// i + shift, and a row entering the horizon (i + shift > N) that of the
// remembered last sample N (same kind and slot: the end of a horizon looks
// like the end of the previous one); the jerk u_i the remembered
// u_{i + shift} (the last one repeated); footstep j, and its pin rows, those
// of the remembered footstep j + foot_shift (the last one repeated). A person
// slot's rows follow the person: slots keep their person's id while in view
// (CrowdPrediction), and a slot that was empty remembers its rows free.
//
// A walk with nobody in view and no obstacle is periodic: the problem of a
// period is, up to a translation, the one of two physical steps (2 N_s
// samples) before when the state relative to the support foot, the step
// phase and the reference velocities are the same. Such a period starts
// from that solve as it was, the thesis's guess (8.2) and (8.3) (Bohórquez
// Dorante, 2018, section 8.3.3): its active set row by row, its jerks, its
// footsteps translated by the support foot's displacement. The memory keeps
// the last 2 N_s solves for it (PeriodicGuess::FourStepsCertified, the
// stopping continuation that ignores people: 4 N_s, for a walk that repeats
// every four steps).
//
// A solve may also start from another hierarchy's memory of the same layout
// (solve_from): the stopping continuation among people from the plan's own
// solve, whose sample i + 1 is the continuation's sample i. The stopping
// continuations' solvers complete the shifted guess (ShiftedGuess::Completed)
// where the memory says nothing right: the jerks entering the horizon, and
// the footsteps pinned or newly placed.
#pragma once

#include "problem.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/solver/lexls.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

namespace safewalk::planner {

/// When a solve happens: the state's stamp and the start time of its support foot.
struct SolveClock {
  double stamp = 0.0;
  double step_start = 0.0;
};

/// Which guess a solve started from.
enum class WarmGuess : std::uint8_t {
  Cold,      ///< no memory: every row inactive, x = 0
  Shifted,   ///< the last solve shifted by the samples and steps elapsed
  Periodic,  ///< the solve of two steps before, (8.2) and (8.3)
  Borrowed   ///< another hierarchy's last solve shifted (solve_from)
};

/// How the shifted guess fills what the remembered solve does not say.
enum class ShiftedGuess : std::uint8_t {
  /// The last jerk repeated for the samples entering the horizon, footstep
  /// j from the remembered j + steps taken (the last one repeated). The
  /// strategy's solvers: a different guess changes the path of a solve, and
  /// the answers of the deep levels of the hierarchy of time depend on the
  /// path to the solver's accuracy, which changes runs of the tables.
  AsRemembered,
  /// Completed: after a solve that held the rest state at its end, zero
  /// jerks entering the horizon (it stays at rest); footsteps the problem
  /// pins at their pin (0); a footstep newly placed within the horizon
  /// where the gait puts it, s_j = s_(j-2) + s_(j-1) - s_(j-3). The
  /// stopping continuations' solvers.
  Completed
};

/// Which remembered solves the periodic guess (8.2)-(8.3) looks back to.
enum class PeriodicGuess : std::uint8_t {
  /// The solve of two steps before (2 N_s samples, by its stamp), matched to
  /// 1e-3 with the same support heading; the solver certifies the guess when
  /// its x agrees with it. The strategy's solvers.
  TwoSteps,
  /// The two-steps guess above when it matches; else the nearer in
  /// signature of the solves 2 N_s and 4 N_s remembered solves back (a walk
  /// whose feet's yaws alternate repeats every four steps: the stopping
  /// continuation of a Safe SQP walk), matched to 1e-2 in the state
  /// and the support heading, and certified by the solver whatever its x
  /// (WarmStart::certify: the answer does not depend on the guess), when
  /// the solves between are of consecutive periods. The stopping
  /// continuation that ignores people.
  FourStepsCertified
};

/// What of the prepared guess the first level solved alone starts from.
enum class FirstLevelGuess : std::uint8_t {
  SetAndPoint,  ///< its first level's active set and its x
  PointOnly     ///< its x alone
};

class HierarchySolver {
 public:
  /// `identification_scale` multiplies config.solver.identification_weight
  /// for the solves of the whole problem (at most 0.1); the first level
  /// solved alone keeps config.solver's.
  HierarchySolver(const PlannerConfig& config, Hierarchy hierarchy, int person_slots,
                  ShiftedGuess guess = ShiftedGuess::AsRemembered, double identification_scale = 1.0,
                  PeriodicGuess periodic = PeriodicGuess::TwoSteps);

  const ProblemBuilder& builder() const { return *builder_; }

  /// Builds the problem from `data` with `active_horizon` constrained
  /// samples (stored in data.active_horizon) and solves it, warm-started
  /// from the memory: the periodic guess when it applies, else the memory
  /// shifted to `now`.
  const solver::Result& solve(PeriodData& data, int active_horizon, const SolveClock& now);

  /// The work limits of the next solves (solver::LexLsSolver::set_work_limits).
  void set_work_limits(int max_iterations, int max_active_set_changes) {
    solver_.set_work_limits(max_iterations, max_active_set_changes);
    first_solver_.set_work_limits(max_iterations, max_active_set_changes);
  }

  /// Builds and solves as solve(), warm-started from the memory of
  /// `source` (another hierarchy's solver of the same layout: horizon,
  /// footsteps, person slots) shifted to `now`, when it has one and the
  /// layouts agree; else from this solver's own memory, as solve(). When
  /// both exist, the guess kept is the one whose x violates the first
  /// level less (sum of squared violations).
  const solver::Result& solve_from(const HierarchySolver& source, PeriodData& data, int active_horizon,
                                   const SolveClock& now);

  /// Builds the problem and its guess as solve_from() does, then solves the
  /// problem's first level alone (a one-level problem, from the guess's
  /// first level). The least-squares violation of the first level is unique
  /// and comes first in the whole problem too: the first level holds in
  /// this answer exactly when it holds in the whole solve's, which a level
  /// that cannot hold reaches with more work (the last level solved among
  /// the first level's minimizers). The guess stays prepared for
  /// solve_prepared(); nothing is remembered.
  /// With FirstLevelGuess::PointOnly the first level starts from the
  /// guess's x alone (the solver's identification phase names its set).
  const solver::Result& solve_first_level_from(const HierarchySolver& source, PeriodData& data, int active_horizon,
                                               const SolveClock& now,
                                               FirstLevelGuess guess = FirstLevelGuess::SetAndPoint);
  /// Solves the whole problem from the guess solve_first_level_from()
  /// prepared: the same solve as solve_from() with its arguments.
  const solver::Result& solve_prepared();

  /// Remembers the active set and x of `r`, the last solve of this hierarchy, made at `now`.
  void remember(const solver::Result& r, const SolveClock& now);

  /// Sets the warm start from the memory shifted by `shift` samples and
  /// `foot_shift` footsteps; cold (every row inactive, x = 0) without memory
  /// or when shift is outside [0, N].
  void prepare_warm_start(int shift, int foot_shift);
  /// The same from the memory of `source` (same layout).
  void prepare_warm_start(const HierarchySolver& source, int shift, int foot_shift);

  bool has_memory() const { return has_memory_; }
  /// The guess of the last solve (or of prepare_warm_start).
  WarmGuess warm_guess() const { return warm_guess_; }
  const solver::ActiveSet& warm_set() const { return warm_set_; }
  /// Rows whose state in the last solve's guess differs from its answer's
  /// (the thesis's lower bound on the active-set changes, section 8.3.3).
  int wrong_rows() const { return wrong_rows_; }
  const Eigen::VectorXd& warm_x() const { return warm_x_; }

 private:
  // What makes a period's problem the same as another's up to a translation.
  struct Signature {
    double stamp = 0.0;
    bool periodic = false;  // nobody in view, no obstacle: a walk that can repeat
    bool stopping = false;
    int active_horizon = 0;
    double step_elapsed = 0.0;
    Footstep support;
    AxisState x0x = AxisState::Zero(), x0y = AxisState::Zero();  // relative to the support foot's position
    std::vector<Vec2> velocity_ref;
  };
  // One remembered solve.
  struct Snapshot {
    bool valid = false;
    double stamp = 0.0;  // of its solve, valid or not (cycle_match: solves of consecutive periods)
    Signature signature;
    std::vector<solver::Bound> rows;  // by index(sample, kind, slot)
    Eigen::VectorXd x;
  };

  // Position of the row tagged (sample, kind, slot) in a memory table. A
  // slot is a person slot 0..P-1 or a footstep pin's footstep 1..J: the
  // stride holds max(P, J) + 1 slots, so that every tag has its own entry.
  int index(int sample, int kind, int slot) const {
    return (sample * kNumRowKinds + kind) * slot_stride_ + slot;
  }
  int index(const RowTag& t, int sample, int slot) const { return index(sample, static_cast<int>(t.kind), slot); }
  // The remembered state that the row tagged `t` starts from, `shift`
  // samples and `foot_shift` footsteps later.
  solver::Bound guess_for(const std::vector<solver::Bound>& memory, const RowTag& t, int shift, int foot_shift) const;
  // Whether `source`'s memory tables have this solver's layout.
  bool same_layout(const HierarchySolver& source) const;
  // The shift in samples and footsteps from `source`'s remembered solve to `now`.
  int shift_from(const HierarchySolver& source, const SolveClock& now) const;
  int foot_shift_from(const HierarchySolver& source, const SolveClock& now) const;
  void sign(const PeriodData& data, const SolveClock& now, Signature& s) const;
  // The remembered solve two steps before whose problem is this one's up to
  // a translation, or nullptr.
  const Snapshot* periodic_match() const;
  // PeriodicGuess::FourStepsCertified: the nearer in signature of the
  // solves 2 N_s and 4 N_s remembered solves back, when every solve between
  // is a period's after the one before (a solver used in some periods only
  // counts no time by its solves), or nullptr.
  const Snapshot* cycle_match() const;
  // Whether `then`'s problem is this one's up to a translation, to `tolerance`.
  bool same_problem(const Signature& then, double tolerance, double heading_tolerance, double* distance) const;
  void prepare_periodic(const Snapshot& then);
  void count_wrong_rows(const solver::Result& r);
  // sum over the first level's rows of the squared violation at x.
  double first_level_residual(const Eigen::VectorXd& x);
  void shift_footsteps(const HierarchySolver& source, int foot_shift);
  // Builds the problem from `data` and prepares the guess of solve_from().
  void prepare_from(const HierarchySolver& source, PeriodData& data, int active_horizon, const SolveClock& now);

  std::unique_ptr<ProblemBuilder> builder_;
  ShiftedGuess guess_ = ShiftedGuess::AsRemembered;
  PeriodicGuess periodic_ = PeriodicGuess::TwoSteps;
  bool certify_guess_ = false;  // the prepared periodic guess is the cycle match's: certified whatever its x
  solver::LexLsSolver solver_;
  int slot_stride_ = 1;         // slots per (sample, kind) in a memory table: max(P, J) + 1
  int period_samples_ = 0;      // 2 N_s: two physical steps
  double tau_ = 0.0;            // sampling period, s
  double step_duration_ = 0.0;  // T, s
  double period_gap_ = 0.0;     // s: the longest gap between the solves of two consecutive periods
  solver::ActiveSet warm_set_;
  Eigen::VectorXd warm_x_;
  WarmGuess warm_guess_ = WarmGuess::Cold;
  int wrong_rows_ = 0;
  solver::ActiveSet spare_set_;  // the other candidate guess (solve_from), sized once
  Eigen::VectorXd spare_x_;
  Eigen::VectorXd ax_;  // first level's A x
  std::vector<solver::Bound> memory_;  // active-set state of the last solve, by index(sample, kind, slot)
  bool has_memory_ = false;
  Eigen::VectorXd memory_x_;        // x of the remembered solve
  bool memory_rest_ = false;        // its problem held the rest state at its last sample
  int memory_used_ = 0;             // footsteps it placed (the others pinned)
  Vec2 memory_support_ = Vec2::Zero();  // its support foot's position
  double memory_stamp_ = 0.0;       // state stamp of the remembered solve
  double memory_step_start_ = 0.0;  // start time of its support foot
  Signature current_;               // of the last solve's period
  std::vector<Snapshot> history_;   // the last 2 N_s (FourStepsCertified: 4 N_s) remembered solves, a ring
  int history_next_ = 0;            // the ring's slot for the next one
  // The first level alone (solve_first_level_from): its problem, guess and
  // solver, sized once.
  solver::Problem first_problem_;
  solver::ActiveSet first_set_;
  solver::LexLsSolver first_solver_;
};

}  // namespace safewalk::planner
