// safewalk::sim — how the simulated people move (docs/crowds.md): the
// inattentive crowd of the thesis (assumption 6, constant velocity), the
// social force model (Helbing & Molnár 1995; Helbing, Farkas & Vicsek 2000;
// group attraction of Moussaïd et al. 2010) and ORCA (van den Berg, Guy, Lin
// & Manocha 2011). Whatever the model, the planner predicts every person at
// constant velocity: the models measure what that assumption costs.
//
// Every model is deterministic: people are visited in the order of the
// vector, sub-steps are fixed, nothing is random after the crowd is drawn.
#pragma once

#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/sim/crowd.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace safewalk::sim {

enum class CrowdModelKind : std::uint8_t {
  Inattentive,  ///< constant velocity (assumption 6): the thesis's crowd, the default
  SocialForce,  ///< social force model
  Orca,         ///< optimal reciprocal collision avoidance
};
const char* to_string(CrowdModelKind kind);
/// "inattentive" | "social_force" | "orca"; nullopt for any other name.
std::optional<CrowdModelKind> parse_crowd_model(const std::string& name);

/// Social force model, per unit mass (forces are accelerations, m/s^2).
/// Defaults: Helbing, Farkas & Vicsek 2000 (A = 2000 N, B = 0.08 m,
/// k = 1.2e5 kg/s^2, kappa = 2.4e5 kg/(m s), tau = 0.5 s, m = 80 kg), the
/// anisotropy of Helbing & Johansson, group attraction of Moussaïd et al. 2010.
struct SocialForceParams {
  double relaxation_time = 0.5;     ///< tau_i (s): the driving force is (v0_i - v_i) / tau_i
  double strength = 25.0;           ///< A_i / m_i (m/s^2) of the repulsion from people and the robot
  double range = 0.08;              ///< B_i (m)
  double wall_strength = 25.0;      ///< A_i / m_i (m/s^2) of the repulsion from walls
  double wall_range = 0.08;         ///< B_i (m) for walls
  double body_stiffness = 1500.0;   ///< k / m_i (1/s^2): body force k g(r - d) n on contact
  double friction = 3000.0;         ///< kappa / m_i (1/(m s)): sliding friction kappa g(r - d) dv_t t on contact
  /// lambda in w(phi) = lambda + (1 - lambda) (1 + cos phi) / 2: the weight
  /// of a repulsion from behind (phi = 180 deg); 1 = isotropic.
  double anisotropy = 0.12;
  /// beta_2 (m/s^2): pull of a group member towards the group's centre once
  /// farther than (n - 1) group_threshold (Moussaïd et al. 2010: (n - 1) / 2 m).
  double group_attraction = 3.0;
  double group_threshold = 0.6;     ///< m per member beyond the first (half the generator's spacing)
  double wall_cutoff = 2.0;         ///< m from the body beyond which walls are not looked for
  double substep = 0.01;            ///< s: fixed integration step inside the period
};

/// ORCA. Between people the responsibility is 1/2 each (reciprocal); the
/// robot is avoided with `robot_responsibility` (1: the people do not count on
/// the robot to avoid them). The nearest wall point is a static point
/// obstacle (responsibility 1, a hard constraint of the linear programs).
struct OrcaParams {
  double time_horizon = 2.0;          ///< s, tau of the velocity obstacles of people and the robot
  double wall_time_horizon = 1.0;     ///< s, for the nearest wall point
  double robot_responsibility = 1.0;  ///< share of the avoidance of the robot a person takes, [0.5, 1]
  double wall_cutoff = 2.0;           ///< m from the body beyond which walls are not looked for
  double substep = 0.05;              ///< s: one new velocity per sub-step
};

/// The model of a scenario and its parameters (YAML: the `crowd:` keys).
struct CrowdModelParams {
  CrowdModelKind kind = CrowdModelKind::Inattentive;
  /// v_max = max_speed_factor |v0| for a walking person (Helbing & Molnár 1995: 1.3).
  double max_speed_factor = 1.3;
  /// m/s: v_max of a standing person (v0 = 0), who may step aside.
  double standing_max_speed = 0.3;
  SocialForceParams social_force;
  OrcaParams orca;
};
/// "" when valid, else the first problem, naming the parameter (the YAML key).
std::string validate(const CrowdModelParams& params);

/// What a person wants: the velocity they were generated with, and their group.
struct CrowdAgent {
  Vec2 desired_velocity = Vec2::Zero();  ///< v0_i (m/s)
  std::uint32_t group = 0;               ///< 0: alone; else people with the same number walk together
};

/// The robot as the people see it: a disc of radius D_robot moving at the
/// CoM's velocity during the period.
struct RobotDisc {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  double radius = 0.5;
};

class CrowdModel {
 public:
  virtual ~CrowdModel() = default;
  /// Moves `people` (the agents' order) over dt seconds; the robot moves
  /// linearly from `robot` meanwhile.
  virtual void step(std::vector<Person>& people, const RobotDisc& robot, double dt) = 0;
};

/// The model for `agents` (one per person, the order of the people) in
/// `map` (may be null: no walls). Throws std::invalid_argument when
/// validate(params) finds a problem.
std::unique_ptr<CrowdModel> make_crowd_model(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
                                             std::shared_ptr<const obstacles::ObstacleMap> map);

/// Agents of people at t = 0: desired velocity = their velocity; groups[i]
/// (empty: everybody alone).
std::vector<CrowdAgent> agents_of(const std::vector<Person>& people, const std::vector<std::uint32_t>& groups);

/// The speed cap of one agent.
double max_speed(const CrowdModelParams& params, const CrowdAgent& agent);

// ---- the pieces of the models, for the tests ----------------------------------

namespace social_force {

/// w(phi) = lambda + (1 - lambda) (1 + cos phi) / 2, cos phi = e . (-n):
/// `heading` the person's direction of motion (unit or zero: w = 1),
/// `normal` the unit vector from the other towards the person.
double anisotropy_weight(double lambda, const Vec2& heading, const Vec2& normal);

/// Force per unit mass on person i from a disc j (another person or the
/// robot): A exp((r - d) / B) w n + k g(r - d) n + kappa g(r - d) ((v_j - v_i) . t) t,
/// r = r_i + r_j, d = |x_i - x_j|, n = (x_i - x_j) / d, t = (-n_y, n_x),
/// g(x) = max(x, 0).
Vec2 pair_force(const SocialForceParams& p, const Vec2& xi, const Vec2& vi, double ri, const Vec2& heading,
                const Vec2& xj, const Vec2& vj, double rj);

/// Force per unit mass from the nearest wall point q (no anisotropy, walls are
/// always felt): A_w exp((r_i - d) / B_w) n + k g(r_i - d) n - kappa g(r_i - d) (v_i . t) t,
/// n from q towards x_i (towards free space when x_i is inside: `inside`).
Vec2 wall_force(const SocialForceParams& p, const Vec2& xi, const Vec2& vi, double ri, const Vec2& q, bool inside);

}  // namespace social_force

namespace orca {

/// A half-plane of velocities: v is allowed when det(direction, v - point) >= 0
/// (left of the directed line); direction is a unit vector.
struct Line {
  Vec2 point = Vec2::Zero();
  Vec2 direction = Vec2(1.0, 0.0);
};

/// ORCA_i|j (van den Berg et al. 2011, section 4): the truncated velocity
/// obstacle of j for i with time horizon `horizon`; u the smallest change of
/// the relative velocity v_i - v_j out of it, n its outward normal; the line
/// through v_i + responsibility u with normal n. Overlapping discs use the
/// velocity obstacle of the time step `dt` instead (push apart within dt).
Line half_plane(const Vec2& xi, const Vec2& vi, double ri, const Vec2& xj, const Vec2& vj, double rj,
                double horizon, double responsibility, double dt);

/// The velocity of |v| <= max_speed that satisfies every line and is the
/// closest to `preferred` (the 2-D linear program, lines in order); when no
/// velocity satisfies them all, the one that minimises the largest violation
/// of lines [hard, n) while satisfying lines [0, hard) (the 3-D linear
/// program). `infeasible` (optional) tells which happened.
Vec2 solve(const std::vector<Line>& lines, std::size_t hard, double max_speed, const Vec2& preferred,
           bool* infeasible = nullptr);

}  // namespace orca

}  // namespace safewalk::sim
