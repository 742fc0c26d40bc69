// safewalk::planner — parameters of the robot, the MPC and the strategies.
//
// Defaults are the thesis's tables 8.1-8.2; config/server.yaml holds the same
// values with units and comments. load_config() reads any subset of keys over
// the defaults and validates the result once.
#pragma once

#include "safewalk/solver/lexls.hpp"

#include <stdexcept>
#include <string>

namespace safewalk::planner {

/// Thrown for a missing/unreadable/malformed configuration or a bad value;
/// the message names the file, the key and the value.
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

/// Table 8.1 (see DESIGN.md for the reading of (w, l)).
struct RobotParams {
  double com_height = 0.80;     ///< c_z, m
  double gravity = 9.81;        ///< m/s^2
  double foot_length = 0.24;    ///< l, along the foot's x axis, m (7.11a)
  double foot_width = 0.14;     ///< w, across the foot, m (7.11a, 7.11c)
  double stride_W = 0.30;       ///< W, lateral size of the CoM region, m (7.11b)
  double stride_L = 0.30;       ///< L, forward size of the CoM region, m (7.11b)
  double d0 = 0.01;             ///< feet separation, m (7.11c)
  double robot_radius = 0.50;   ///< D_robot, m
  double person_radius = 0.50;  ///< D_person (when a Person's radius is not positive), m
  double obstacle_radius = 0.50;///< radius of the body cylinder against static obstacles, m
  double body_height = 1.50;    ///< height of that cylinder, m
  double omega() const;         ///< sqrt(g / c_z)
};

struct MpcParams {
  double tau = 0.1;             ///< sampling period, s
  int samples_per_step = 8;     ///< N_s: fixed step duration N_s * tau
  int horizon_samples = 18;     ///< N (H = N tau)
  int min_horizon_samples = 8;  ///< N_min of the deferrable stop (4.27)
  double max_jerk = 0.0;        ///< |jerk| bound per axis, m/s^3; 0 = unbounded (as the thesis)
  bool terminal_rest = true;    ///< "stop at the end" (x_N in T_Omega) of every hierarchy (1, 3, 4, 5)
                                ///< while someone is in view: the robot is at rest (c_dot_N = c_ddot_N
                                ///< = 0) at the end of the horizon, not only capturable (7.54); with
                                ///< nobody in view (Plain), (7.54) only, as the walking of chapter 7
  double jerk_unit = 10.0;      ///< m/s^3: unit of the jerk variables given to the solver
                                ///< (scaling only; the plan does not depend on it)
  double reach_speed = 2.0;     ///< m/s, bound on the CoM speed used to leave out the rows of
                                ///< people out of reach (exact pruning; 0 = keep every row)
  double state_margin = 0.10;   ///< a state whose CoM is farther than this outside the
                                ///< support foot's kinematic region (7.11b) is refused, m
  double step_duration() const { return tau * samples_per_step; }
};

/// Weights of the objectives (7.55) in the last level (squared, relative).
struct Weights {
  double velocity = 1.0;        ///< CoM velocity tracking
  double cop_centre = 1e-1;     ///< CoP at the foot centre
  double jerk = 1e-4;           ///< jerk (smoothness, regularization)
  double capture_point = 1e-1;  ///< p_N = xi_N (7.51) as an objective
  double comfort = 1.0;         ///< distance >= d_ref from people
};

struct CrowdParams {
  double fov = 4.0;                   ///< D_fov, m (4.3)
  double position_uncertainty = 0.0;  ///< D_p, m, when the observation gives none
  double velocity_uncertainty = 0.0;  ///< D_v, m/s, when the observation gives none
  double comfort_distance = 1.5;      ///< d_ref, CoM-to-person-centre, m (7.55)
  double safety_margin = 0.01;        ///< m added to D(t) (7.37): keeps plans that touch the
                                      ///< constraint from touching the person by round-off
  int max_people = 256;               ///< larger observations are refused
  /// Hierarchy 3 only (an extension, not the thesis's hierarchy): C_i keeps
  /// the real discs (D_robot + D_person + safety_margin); the uncertainty
  /// margin D_p + D_v t goes to levels C'_1 > ... > C'_N after every C_i and
  /// before the objectives. false: one level per sample with D(t) of (7.37).
  bool split_uncertainty = false;
};

struct GoalParams {
  double default_max_speed = 0.5;   ///< m/s, GOAL_POSITION without max_speed
  double max_speed_limit = 2.0;     ///< m/s; faster goals are impossible and refused
  double max_goal_distance = 1000;  ///< m; farther position goals are refused
  double position_tolerance = 0.10; ///< m; goal reached when the CoM is this close and at rest
  double stop_speed = 0.05;         ///< m/s: "at rest"
  double settle_speed = 0.10;       ///< m/s: below it a stopping robot settles on its support foot
  double approach_time = 2.0;       ///< s: GOAL_POSITION reference speed = min(max_speed, distance / approach_time)
};

struct PlannerConfig {
  RobotParams robot;
  MpcParams mpc;
  Weights weights;
  CrowdParams crowd;
  GoalParams goal;
  Strategy strategy = Strategy::Mitigation;
  std::string map_file;             ///< OctoMap (.bt/.ot); empty = no static obstacles
  solver::Settings solver;

  /// Empty when consistent, else the first problem found (key and value).
  std::string validate() const;
};

/// Reads a YAML file over the defaults; throws ConfigError. Relative map
/// paths are resolved against the file's folder.
PlannerConfig load_config(const std::string& path);

}  // namespace safewalk::planner
