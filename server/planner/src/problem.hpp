// safewalk::planner — the MPC problem builder: rows of the walking problem,
// grouped per sample, assembled into the levels of a safe navigation strategy.
//
// Decision variables (n = 2N + 2J):  U = (jerk_x[0..N-1], jerk_y[0..N-1],
// s_x[1..J], s_y[1..J]) — the CoM jerks and the positions of the next J
// footsteps (footstep 0 is the support foot, fixed). Step duration and
// orientation are fixed for now (table 8.2); they enter only through the
// footstep schedule (which foot supports sample i) and the foot frame angle,
// so that Safe SQP can later make them variables by linearizing these rows.
//
// Row groups (one per sample i = 1..N):
//   F_i  feasibility: CoP in the support foot (7.11a), CoM in its kinematic
//        region (7.11b), the step that starts at i placed by (7.11c), and at
//        i = N the terminal capture-point constraint (7.54) ("stop at the end";
//        passive safety, and any plan that stops, also ask c_dot_N = c_ddot_N = 0)
//   O_i  static obstacle halfspace at sample i (hard in every strategy)
//   C_i  collision avoidance with each predicted person (C.7, 7.37)
//   J    objectives (7.55): velocity tracking, CoP centred, jerk, capture
//        point p_N = xi_N, comfort distance d_ref (soft inequality)
//   C'_i the uncertainty margin of C_i in its own level (crowd.split_uncertainty)
// Strategies stack them into levels (chapter 4 of the thesis (Bohórquez
// Dorante, 2018); "{A, B}" is one level, ">" a strict priority):
//   emergency_stop / deferrable_stop (Hierarchy 1): {F, O, C} > J
//   mitigation (Hierarchy 3):          {F, O} > C_1 > ... > C_N > J
//     with crowd.split_uncertainty:    {F, O} > C_1 > ... > C_N > C'_1 > ... > C'_N > J
//   mitigation_relaxed (Hierarchy 4):  {F_1, C_1, O} > {F_2, C_2} > ... > {F_N, C_N} > J
//   collision_first (Hierarchy 5):     {C, O} > F_1 > ... > F_N > J
#pragma once

#include "model.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"
#include "safewalk/solver/lexls.hpp"

#include <cstdint>
#include <vector>

namespace safewalk::planner {

/// Shape of the levels of a strategy.
/// Plain: {F, O} > objectives, what Hierarchy 3 reduces to when nobody is in
/// view (its collision levels are then empty and constrain nothing).
enum class Hierarchy : std::uint8_t { PassiveSafety, TimeMitigation, Relaxed, CollisionFirst, Plain };
Hierarchy hierarchy_of(Strategy s);

/// What a row is, so that its active-set state can be carried to the next
/// period (shifted by one sample) and its violation attributed. The robot's
/// own rows (CopX .. UnusedY) come first: is_robot_row() relies on the order.
enum class RowKind : std::uint8_t {
  CopX, CopY, ComX, ComY, Step, TermX, TermY, RestX, RestY, RestAccX, RestAccY, UnusedX, UnusedY,
  Obstacle, Person,
  VelX, VelY, CentreX, CentreY, JerkX, JerkY, CpX, CpY, Comfort,
  PersonMargin  ///< the uncertainty margin of a person (crowd.split_uncertainty)
};
/// Number of row kinds (RowKind::PersonMargin is the last).
constexpr int kNumRowKinds = static_cast<int>(RowKind::PersonMargin) + 1;
const char* to_string(RowKind kind);
/// The robot's own rows (CoP, CoM region, step placement, capture point,
/// rest, unused footsteps): what Hierarchies 4 and 5 may relax.
constexpr bool is_robot_row(RowKind kind) { return kind <= RowKind::UnusedY; }
/// The kind `offset` places after `first` in the declaration order.
constexpr RowKind row_kind_after(RowKind first, int offset) {
  return static_cast<RowKind>(static_cast<int>(first) + offset);
}

/// Where a row comes from: sample (0 for the footstep pins), kind, and the
/// person slot (person and comfort rows) or footstep (footstep pins).
struct RowTag {
  std::int16_t sample = 0;
  RowKind kind = RowKind::CopX;
  std::int16_t slot = 0;
};

/// A person predicted over the horizon, in a stable slot.
struct PredictedPerson {
  bool active = false;
  std::uint32_t id = 0;
  Vec2 position = Vec2::Zero();  ///< at sample 0
  Vec2 velocity = Vec2::Zero();  ///< constant (4.9)
  double radius = 0.5;           ///< D_person
  /// Linearization normal per sample (from the robot's side towards the
  /// robot, C.7): normals[i] for i = 1..N.
  std::vector<Vec2> normals;
};

/// A separating halfspace normal . c >= offset for one sample.
struct SampleHalfspace {
  bool active = false;
  Vec2 normal = Vec2::Zero();
  double offset = 0.0;
};

/// Everything one period's rows depend on (filled by the planner).
struct PeriodData {
  AxisState x0x = AxisState::Zero(), x0y = AxisState::Zero();
  Footstep support;
  double step_elapsed = 0.0;
  int active_horizon = 0;       ///< samples constrained (deferrable stop: <= N)
  bool stopping = false;        ///< the goal is to stop: end at rest in every hierarchy
  std::vector<Vec2> velocity_ref;      ///< per sample 1..N (index i)
  std::vector<PredictedPerson> people; ///< slots
  std::vector<SampleHalfspace> obstacles;  ///< per sample 1..N
  double position_uncertainty = 0.0;   ///< D_p
  double velocity_uncertainty = 0.0;   ///< D_v
  double follow_tau = 0.0;             ///< tau of the plan the robot follows (0: mpc.tau); the
                                       ///< nonlinear MPC's box is centred on it

  /// Whether some person slot is active (someone is in view).
  bool anyone_in_view() const {
    bool anyone = false;
    for (const auto& p : people) anyone |= p.active;
    return anyone;
  }
};

/// Writes row `row` of L as the halfspace  n . c_i >= offset  on the CoM at
/// sample i, c_i = F_pos[i] x0 + G_pos[i] U per axis (the form of the
/// obstacle rows, of the collision rows (C.7) and of the comfort rows), each
/// side scaled by `weight` (1 for a constraint, the square root of the
/// objective's weight for an objective):
///   A(row, jerks x) = (weight n_x) G_pos[i],  A(row, jerks y) = (weight n_y) G_pos[i],
///   lb(row) = weight (offset - (n_x F_pos[i] x0x + n_y F_pos[i] x0y)).
/// Only those entries are written: the row is expected cleared (other
/// columns 0, ub = +inf).
void write_halfspace_row(const Prediction& P, const AxisState& x0x, const AxisState& x0y, int i, const Vec2& n,
                         double offset, double weight, solver::Level& L, int row);

/// Cursor over the rows of one level: begin() fully rewrites the next row
/// (coefficients zero, bounds free, its tag), so stale data never leaks
/// between periods; a row that does not apply this period stays free.
struct LevelWriter {
  solver::Level& L;
  std::vector<RowTag>& tags;
  int r = 0;
  int begin(RowKind kind, int sample, int slot);
};

/// The row families of the problem (a level is a list of blocks).
enum class RowGroup : std::uint8_t { Feasibility, Obstacle, Collision, CollisionMargin, Objective };
struct RowBlock {
  RowGroup group;
  int sample;  ///< 1..N; 0 for the objective block (all samples)
};
/// The blocks of each level of hierarchy `h` over N samples, in priority
/// order (the strategies of the header comment; split_uncertainty:
/// crowd.split_uncertainty).
std::vector<std::vector<RowBlock>> level_layout(Hierarchy h, int N, bool split_uncertainty);

/// Builds and holds the lexicographic problem of one hierarchy, for a given
/// horizon and number of person slots. Sizes never change after
/// construction, so refilling every period does not allocate.
class ProblemBuilder {
 public:
  ProblemBuilder(const PlannerConfig& config, Hierarchy hierarchy, int person_slots);

  /// Fills every level from `data`.
  void build(const PeriodData& data);
  /// The problem of another mpc.tau (the next build()'s), sizes unchanged,
  /// without allocation: the Safe SQP period's fixed-timing problem of tau*.
  void set_tau(double tau);

  /// The solver works in scaled variables: a jerk variable is the jerk in
  /// units of mpc.jerk_unit (m/s^3), so that jerks and footsteps (m) are of
  /// the same order and minimum-norm steps are well scaled. physical(x)
  /// returns the jerks in m/s^3 and the footsteps in m (into `out`, sized n).
  void physical(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;

  int num_variables() const { return n_; }
  int horizon() const { return N_; }
  int footstep_variables() const { return J_; }
  int person_slots() const { return P_; }
  Hierarchy hierarchy() const { return hierarchy_; }
  const solver::Problem& problem() const { return problem_; }
  const std::vector<std::vector<RowTag>>& tags() const { return tags_; }
  const Prediction& prediction() const { return pred_; }

  /// Index of foot (0 = support) on the ground at sample i, given the phase.
  int foot_at(int i, double step_elapsed) const;
  /// Number of footsteps after the support foot that start within the horizon.
  int footsteps_used(double step_elapsed) const;

  /// Index of the variable of footstep j (1..J), axis 0 = x, 1 = y.
  int step_var(int j, int axis) const { return 2 * N_ + axis * J_ + (j - 1); }
  /// Levels that must hold exactly for the plan to be safe to follow.
  int hard_level() const { return 0; }
  /// The level holding C_i (collision at sample i); -1 when C_i shares a
  /// level (Hierarchy 1 and 5).
  int collision_level(int i) const;

  /// Max violation of the collision rows of sample i at x (0 when satisfied),
  /// and the slot that attains it.
  double collision_violation(const PeriodData& data, const Eigen::VectorXd& x, int i, int* slot) const;
  /// Max violation of the rows of level `level` at x (and which row, if asked).
  double level_violation(const Eigen::VectorXd& x, int level, RowTag* worst = nullptr) const;
  /// Max violation at x of the robot's own rows (CoP, CoM region, step
  /// placement, capture point, rest), whatever their level: what Hierarchies
  /// 4 and 5 may relax.
  double feasibility_violation(const Eigen::VectorXd& x, RowTag* worst = nullptr) const;

 private:
  using Group = RowGroup;
  using Block = RowBlock;
  using RowWriter = LevelWriter;

  void lay_out_levels();
  void allocate_levels();
  int rows_of(const Block& b) const;
  bool out_of_reach(const PeriodData& d, const Vec2& m, const Vec2& n, double D, double t) const;
  bool in_horizon(int i, const PeriodData& d) const { return i >= 1 && i <= d.active_horizon; }
  void write_block(const Block& b, const PeriodData& data, RowWriter& w) const;
  // Row writers, one per family (F_i, its terminal rows, O_i, C_i, J).
  void write_feasibility(int i, const PeriodData& d, RowWriter& w) const;
  void write_foot_frame_row(RowKind kind, int i, const Eigen::MatrixXd& F, const Eigen::MatrixXd& G, int j,
                            double ca, double sa, double lo, double hi, const PeriodData& d, RowWriter& w) const;
  void write_step_row(int i, int j, const PeriodData& d, RowWriter& w) const;
  void write_terminal(int i, int j, const PeriodData& d, RowWriter& w) const;
  void write_footstep_pins(const PeriodData& d, RowWriter& w) const;
  void write_obstacle(int i, const PeriodData& d, RowWriter& w) const;
  void write_collision(int i, bool margin, const PeriodData& d, RowWriter& w) const;
  void write_objectives(const PeriodData& d, RowWriter& w) const;
  void write_tracking(int s, const PeriodData& d, RowWriter& w) const;
  void write_comfort(int s, const PeriodData& d, RowWriter& w) const;
  void write_capture_objective(const PeriodData& d, RowWriter& w) const;

  PlannerConfig config_;
  Hierarchy hierarchy_;
  int N_ = 0, J_ = 0, P_ = 0, n_ = 0;
  Prediction pred_;
  std::vector<std::vector<Block>> layout_;
  solver::Problem problem_;
  std::vector<std::vector<RowTag>> tags_;
  mutable Eigen::VectorXd ax_;  // level_violation's A x (one matrix-vector product), sized for the largest level
};

}  // namespace safewalk::planner
