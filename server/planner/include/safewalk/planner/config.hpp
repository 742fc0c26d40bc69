// safewalk::planner — parameters of the robot, the MPC and the strategies.
//
// Defaults are the thesis's tables 8.1-8.2 (Bohórquez Dorante, 2018);
// config/server.yaml holds the same values with units and comments.
// load_config() reads any subset of keys over the defaults with the strict
// reader (safewalk::yaml): an unknown or misspelt key, a repeated key, a value
// of the wrong type or outside its range (the [ranges] below, also in
// config/server.yaml) is refused with the file, the key, the value, the range
// and the line. validate() checks the same ranges on a config built in code.
#pragma once

#include <cstdint>

#include "safewalk/solver/lexls.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace safewalk::planner {

/// Thrown for a missing/unreadable/malformed configuration or a bad value;
/// the message names the file, the key and the value, e.g.
///   config 'server.yaml': unknown key 'mpc.horizon_sampels' (expected one of: horizon_samples, ...) (line 32)
///   config 'server.yaml': key 'mpc.tau': expected a number in [0.01, 1] s, got '1e-6' (line 30)
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Safe navigation strategies of chapter 4.
enum class Strategy : std::uint8_t {
  EmergencyStop,      ///< Hierarchy 1: passive safety
  DeferrableStop,     ///< Hierarchy 1 with the largest feasible N (4.27)
  Mitigation,         ///< Hierarchy 3: hierarchy of time (4.19)
  MitigationRelaxed,  ///< Hierarchy 4
  CollisionFirst      ///< Hierarchy 5
};
const char* to_string(Strategy s);  ///< "emergency_stop", ...
/// Throws ConfigError("unknown strategy 'x' (expected one of: ...)").
Strategy parse_strategy(const std::string& name);

/// Table 8.1 of the thesis. The table prints the foot as (w, l) = (0.24, 0.14);
/// it is read here as 0.24 m long along the foot's x axis (l) and 0.14 m wide
/// across it (w): a foot longer than wide, as in (7.11a) and (7.11c).
/// [ranges] are what load_config accepts.
struct RobotParams {
  double com_height = 0.80;     ///< c_z, m [0.2, 3]
  double gravity = 9.81;        ///< m/s^2 [1, 30]
  double foot_length = 0.24;    ///< l, along the foot's x axis, m (7.11a) (0, 1]
  double foot_width = 0.14;     ///< w, across the foot, m (7.11a, 7.11c) (0, 1]
  double stride_W = 0.30;       ///< W, lateral size of the CoM region, m (7.11b) (0, 2]
  double stride_L = 0.30;       ///< L, forward size of the CoM region, m (7.11b) (0, 2]
  double d0 = 0.01;             ///< feet separation, m (7.11c) [0, 1]
  double robot_radius = 0.50;   ///< D_robot, m (0, 5)
  double person_radius = 0.50;  ///< D_person (when a Person's radius is not positive), m (0, 5)
  double obstacle_radius = 0.50;///< radius of the body cylinder against static obstacles, m (0, 5);
                                ///< absent from the file: robot_radius
  double body_height = 1.50;    ///< height of that cylinder, m (0, 5]
  double omega() const;         ///< sqrt(g / c_z)
};

struct MpcParams {
  double tau = 0.1;             ///< sampling period, s [0.01, 1]
  int samples_per_step = 8;     ///< N_s: fixed step duration N_s * tau [1, 100]
  int horizon_samples = 18;     ///< N (H = N tau) [2, 200]
  int min_horizon_samples = 8;  ///< N_min of the deferrable stop (4.27) [1, horizon_samples]
  double max_jerk = 0.0;        ///< |jerk| bound per axis, m/s^3; 0 = unbounded (as the thesis) [0, 1e4]
  bool terminal_rest = true;    ///< "stop at the end" (x_N in T_Omega) of every hierarchy (1, 3, 4, 5)
                                ///< while someone is in view: the robot is at rest (c_dot_N = c_ddot_N
                                ///< = 0) at the end of the horizon, not only capturable (7.54); with
                                ///< nobody in view (Plain), (7.54) only, as the walking of chapter 7
  double jerk_unit = 10.0;      ///< m/s^3: unit of the jerk variables given to the solver
                                ///< (scaling only; the plan does not depend on it) [1e-3, 1e4]
  double reach_speed = 2.0;     ///< m/s, bound on the CoM speed used to leave out the rows of
                                ///< people out of reach (exact pruning; 0 = keep every row) [0, 10]
  double state_margin = 0.10;   ///< a state whose CoM is farther than this outside the
                                ///< support foot's kinematic region (7.11b) is refused, m [0, 1]
  double step_duration() const { return tau * samples_per_step; }

  // Safe SQP (docs/safe_sqp.md): the box of the trust region and the bounds
  // on tau. A non-zero interval makes the period solve the nonlinear MPC.
  double step_duration_interval = 0.0;  ///< N_s dtau: width of the step-duration box, s [0, 1]; 0 = fixed
  double step_rotation_interval = 0.0;  ///< dtheta: width of each foot's yaw box, degrees [0, 60]; 0 = fixed
  double tau_min = 0.1;                 ///< lowest sampling period, s [0.01, 1], <= tau; absent from the file: tau
  double tau_max = 0.1;                 ///< highest sampling period, s [0.01, 1], >= tau; absent from the file: tau
};

/// Weights of the objectives (7.55) in the last level (squared, relative).
/// Each in [0, 1e8] (velocity (0, 1e8]): larger weights only swamp the others
/// and the solver's tolerances.
struct Weights {
  double velocity = 1.0;        ///< CoM velocity tracking (0, 1e8]
  double cop_centre = 1e-1;     ///< CoP at the foot centre [0, 1e8]
  double jerk = 1e-4;           ///< jerk (smoothness, regularization) [0, 1e8]
  double capture_point = 1e-1;  ///< p_N = xi_N (7.51) as an objective [0, 1e8]
  double comfort = 1.0;         ///< distance >= d_ref from people [0, 1e8]
  // Safe SQP objectives (7.55) (the thesis gives no weights), with a non-zero interval.
  double duration = 1.0;        ///< (tau - tau_ref) / tau_ref per sample [0, 1e8]
  double heading = 1.0;         ///< foot yaw along the CoM velocity, per sample of each step [0, 1e8]
};

/// The nonlinear MPC's algorithm (docs/safe_sqp.md): Safe SQP (Algorithm 3,
/// trust region, every iterate feasible) or the line-search SQP baseline
/// (Algorithm 2).
enum class SqpMethod : std::uint8_t { Safe, LineSearch };
const char* to_string(SqpMethod m);  ///< "safe", "line_search"
/// Warm start of the first Newton iteration: the previous problem shifted by
/// one sample, or the problem of two physical steps ago (8.2)-(8.3).
enum class SqpWarmStart : std::uint8_t { Shifted, TwoSteps };
const char* to_string(SqpWarmStart w);  ///< "shifted", "two_steps"

/// One Newton iteration of the nonlinear MPC, as recorded in an SqpTrace.
struct SqpIterate {
  SqpMethod method = SqpMethod::Safe;
  int iteration = 0;  ///< k, 1-based within its problem
  bool accepted = false;  ///< x_{k+1} != x_k
  // Algorithm 2 (line search):
  double merit = 0.0;       ///< phi_1(x_k, mu_k) (6.17)
  double merit_next = 0.0;  ///< phi_1(x_{k+1}, mu_k) (phi_1(x_k) when not accepted)
  double directional_derivative = 0.0;  ///< D(phi_1(x_k, mu_k), p_k) (6.19)
  double mu = 0.0;          ///< mu_k (6.21)
  double alpha = 0.0;       ///< the accepted step length (0: none)
  bool correction = false;  ///< the step is p_k + the second-order correction (6.22)
  double violation = 0.0;   ///< ||c^-(x_{k+1})||_inf, m (the hard constraints)
  // Algorithm 3 (trust region):
  double box_scale = 1.0;   ///< the box of this iteration, a fraction of the configured widths
  double rho = 0.0;         ///< (6.42) when the iterate met level 1 and rho was computed, else 0
  bool rho_computed = false;
  bool box_bound_active = false;  ///< x_k + p_k on a side of the box (not tau_min / tau_max)
};

/// The iterations of every problem solved, appended in order (a diagnostic
/// for tests and studies, in code only).
struct SqpTrace {
  std::vector<SqpIterate> iterates;
};

/// Settings of the SQP iterations (used when an interval of MpcParams is
/// not zero).
struct SqpParams {
  SqpMethod method = SqpMethod::Safe;
  double tolerance = 1e-6;          ///< eps of Algorithms 2 and 3 (feasibility, step size) (0, 1e-2]
  int max_iterations = 10;          ///< Newton iterations per problem (K) [1, 1000]
  SqpWarmStart warm_start = SqpWarmStart::Shifted;
  /// Solve the nonlinear MPC even with both intervals zero (in code only, not
  /// a file key: the regression test of the formulation against the
  /// fixed-timing problem).
  bool always = false;
  /// Safe SQP stops at its first feasible iterate (section 8.3's
  /// termination). false (in code only): Algorithm 3 in full, rho (6.42)
  /// accepting the feasible iterates and halving or doubling the box, until
  /// the step test or max_iterations.
  bool stop_at_first_feasible = true;
  /// The period's work budget (in code only; 0: none): once the solver's
  /// active-set changes summed over the period's QPs reach period_changes,
  /// or the period's wall clock period_time_limit seconds (off by default:
  /// plans stay deterministic), no further trust-region iteration starts:
  /// the period publishes its feasible iterate, else solves the last resort
  /// (the fixed-timing problem of the followed tau); SqpStats::termination
  /// "budget".
  int period_changes = 0;
  double period_time_limit = 0.0;
  /// When set (in code only), every Newton iteration is appended to it.
  SqpTrace* trace = nullptr;
};

struct CrowdParams {
  double fov = 4.0;                   ///< D_fov, m (4.3) (0, 100]
  double position_uncertainty = 0.0;  ///< D_p, m, when the observation gives none [0, 5]
  double velocity_uncertainty = 0.0;  ///< D_v, m/s, when the observation gives none [0, 5]
  double comfort_distance = 1.5;      ///< d_ref, CoM-to-person-centre, m (7.55) [0, 10]
  double safety_margin = 0.01;        ///< m added to D(t) (7.37): keeps plans that touch the
                                      ///< constraint from touching the person by round-off [0, 1]
  int max_people = 256;               ///< larger observations are refused [0, 100000]
  /// s: a state more than this after (or before) the stamp of the crowd
  /// observation in force is planned as a passive-safety stop
  /// (PLAN_EMERGENCY_STOP, "crowd stale: ...") (0, 3600]
  double max_age = 0.5;
  /// Hierarchy 3 only (an extension, not the thesis's hierarchy): C_i keeps
  /// the real discs (D_robot + D_person + safety_margin); the uncertainty
  /// margin D_p + D_v t goes to levels C'_1 > ... > C'_N after every C_i and
  /// before the objectives. false: one level per sample with D(t) of (7.37).
  bool split_uncertainty = false;
};

struct GoalParams {
  double default_max_speed = 0.5;   ///< m/s, GOAL_POSITION without max_speed (0, max_speed_limit]
  double max_speed_limit = 2.0;     ///< m/s; faster goals are impossible and refused (0, 5]
  double max_goal_distance = 1000;  ///< m; farther position goals are refused (0, 1e6]
  double position_tolerance = 0.10; ///< m; goal reached when the CoM is this close and at rest (0, 5]
  double stop_speed = 0.05;         ///< m/s: "at rest" (0, 1]
  double settle_speed = 0.10;       ///< m/s: below it a stopping robot settles on its support foot (0, 1]
  double approach_time = 2.0;       ///< s: GOAL_POSITION reference speed = min(max_speed, distance / approach_time) (0, 60]
};

/// Work limits of one solve. About 3x the largest single solve of the
/// tables' 3600 runs (1047 iterations, 1118 active-set changes) apart from
/// their 3 solves that cycle (docs/planner.md, "The solver's work limit").
constexpr int kDefaultMaxIterations = 3000;
constexpr int kDefaultMaxActiveSetChanges = 3000;

/// The solver's settings with the planner's work limits; time_limit 0 (none:
/// plans depend on the inputs only), a robot sets its real-time budget there.
inline solver::Settings solver_defaults() {
  solver::Settings s;
  s.max_iterations = kDefaultMaxIterations;
  s.max_active_set_changes = kDefaultMaxActiveSetChanges;
  return s;
}

/// Work budget of one period: the iterations and the active-set changes
/// summed over the solves that Plan::stats counts (the strategy's: the
/// deferrable stop's horizons, the alarm's diagnosis, the settling
/// schedule's; and the stopping continuation's), each solve limited to what
/// is left of it (docs/planner.md, "The solver's work limit"). 0 = none.
/// The emergency's stopping plan has the per-solve limits only.
/// The defaults: about two thirds of the largest period of the tables'
/// deferrable stop (861 iterations, 1930 changes in its slowest setting,
/// D_p = 0.30, D_v = 0.05), which keeps the tables' cells
/// (docs/planner.md, "The solver's work limit").
constexpr int kDefaultPeriodMaxIterations = 600;
constexpr int kDefaultPeriodMaxActiveSetChanges = 1200;
struct PeriodBudget {
  int max_iterations = kDefaultPeriodMaxIterations;                  ///< [0, 1e7]
  int max_active_set_changes = kDefaultPeriodMaxActiveSetChanges;    ///< [0, 1e7]
};

struct PlannerConfig {
  RobotParams robot;
  MpcParams mpc;
  Weights weights;
  CrowdParams crowd;
  GoalParams goal;
  SqpParams sqp;
  Strategy strategy = Strategy::Mitigation;
  std::string map_file;             ///< OctoMap (.bt/.ot); empty = no static obstacles
  /// The SHA-256 map_file must have (64 lower-case hex digits, as
  /// safewalk-mapgen prints it); "" = not pinned. load_config refuses a config whose map
  /// has another digest, naming both.
  std::string map_sha256;
  /// Read from the file: feasibility_tolerance, dual_tolerance (0, 1e-2];
  /// max_iterations [1, 1e7]; max_active_set_changes [1, 1e7]; time_limit
  /// [0, 60] s; regularization [0, 1]; identification_weight [0, 1).
  /// The work limits are per solve; a solve that reaches one is no plan
  /// (PLAN_SOLVER_FAILURE). Defaults: solver_defaults().
  solver::Settings solver = solver_defaults();
  /// Read from the same `solver:` block: period_max_iterations,
  /// period_max_active_set_changes.
  PeriodBudget period_budget;
  /// Every plan that does not end at rest carries its stopping continuation
  /// (docs/planner.md, "The stopping continuation"). Not a file key: a
  /// server always sends one; only a caller that never loses the planner
  /// may go without (safewalk-eval --no-continuation, docs/performance.md,
  /// "Evaluations").
  bool stopping_continuation = true;

  /// Empty when every value is in its range and consistent, else the first
  /// problem found: "mpc.tau must be in [0.01, 1] s (got 100)".
  std::string validate() const;
};

/// What load_config does with a pinned map (map_sha256).
enum class MapPin : std::uint8_t {
  Check,  ///< hashes the map file and refuses another digest (the key's line named)
  Defer,  ///< checks the pin's form only: the caller loads the map with the pin
          ///< (obstacles::MapOptions::sha256, checked on the very bytes parsed)
};

/// Reads a YAML file over the defaults; throws ConfigError (one line; see
/// above). Relative map paths are resolved against the file's folder.
PlannerConfig load_config(const std::string& path, MapPin pin = MapPin::Check);

/// The whole configuration as server.yaml text (every key, numbers with the
/// digits that read back to the same value): load_config() of it gives
/// `config` again. What `safewalk-server --print-config` prints.
std::string to_yaml(const PlannerConfig& config);

}  // namespace safewalk::planner
