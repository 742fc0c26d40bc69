// Problems shaped like the walking MPC (test and benchmark code, not library
// code): a triple-integrator CoM per axis (piecewise-constant jerk, tau = 0.1 s,
// N samples), CoP = c - c_ddot / omega^2 inside a 0.24 x 0.14 box around
// piecewise-constant footsteps that are variables, CoM region, velocity and
// acceleration limits, step kinematics, CoM-vs-person halfspaces per sample,
// terminal capture point, and objectives = velocity tracking + small jerk +
// footstep regularization. The scenario runs in closed loop (the first jerk
// is applied, people walk, steps are taken) so that consecutive problems are
// what a receding-horizon controller sees; shift() moves a solution and its
// active set by one sample, as the MPC does for its warm start.
#pragma once

#include "safewalk/solver/lexls.hpp"

#include <Eigen/Dense>

#include <random>
#include <vector>

namespace safewalk::solver::testing {

struct WalkingMpcOptions {
  int samples = 18;            ///< N
  int samples_per_step = 8;    ///< N_s
  int footsteps = 2;           ///< footstep variables (the last one lasts to the end)
  int person_slots = 8;        ///< collision rows per sample (unused slots are free rows)
  int people = 4;              ///< people walking towards the robot
  bool hierarchy_of_time = false;  ///< false: 2 levels; true: N + 2 levels
  unsigned seed = 1;
};

class WalkingMpc {
 public:
  explicit WalkingMpc(const WalkingMpcOptions& options);

  int num_variables() const { return 2 * opt_.samples + 2 * opt_.footsteps; }
  /// Overwrites pb with this period's problem (same sizes every period).
  void build(Problem& pb) const;
  /// Shifts a solution of this period's problem by one sample (the next period's guess).
  void shift(const Eigen::VectorXd& x, const ActiveSet& as, Eigen::VectorXd& x_next, ActiveSet& as_next) const;
  /// Applies the first jerk of x, moves people, takes a step when due.
  void advance(const Eigen::VectorXd& x);

 private:
  struct Person {
    Eigen::Vector2d p, v;
  };
  void respawn(Person& person);

  WalkingMpcOptions opt_;
  double tau_ = 0.1, omega2_ = 9.81 / 0.8;
  Eigen::Matrix3d A_;
  Eigen::Vector3d B_;
  Eigen::Vector3d s_[2];  // CoM state per axis (position, velocity, acceleration)
  Eigen::Vector2d support_;
  int side_ = 1;          // +1: left foot supports, -1: right
  int remaining_ = 8;     // samples left on the current support foot
  std::vector<Person> people_;
  std::mt19937 rng_;
};

/// One period of a closed-loop run: its problem, the guess shifted from the
/// previous period's answer, and its own answer (the exact guess).
struct ClosedLoopPeriod {
  Problem problem;
  Eigen::VectorXd x_guess;
  ActiveSet as_guess;
  Eigen::VectorXd x_final;
  ActiveSet as_final;
};

/// The MPC of options in closed loop for `periods` periods, each solved by a
/// LexLsSolver of settings from the shifted guess (the first cold); the
/// first `skip` periods (the start-up transient) are left out.
std::vector<ClosedLoopPeriod> closed_loop(const WalkingMpcOptions& options, const Settings& settings, int periods,
                                          int skip);

}  // namespace safewalk::solver::testing
