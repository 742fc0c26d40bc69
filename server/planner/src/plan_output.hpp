// Plan output: what goes into the published Plan. Samples and footsteps from
// a solution, the hold plan of a robot at rest, the tail of an earlier plan
// to follow, the collision report (definition 4), and the solve statistics.
#pragma once

#include "problem.hpp"
#include "safewalk/planner/config.hpp"
#include "safewalk/planner/types.hpp"
#include "safewalk/solver/lexls.hpp"

#include <chrono>

namespace safewalk::planner {

using Clock = std::chrono::steady_clock;

/// Milliseconds elapsed since t0.
double elapsed_ms(Clock::time_point t0);

/// Starts the plan answering `s`: header fields set, no samples, no
/// footsteps, no collision, no obstacle in range, zero statistics.
void start_plan(Plan& plan, const RobotState& s, const PlannerConfig& cfg);

/// Samples 0..horizon of the solution x (physical units, ProblemBuilder::
/// physical) from the period's initial state, and the footsteps that start
/// within them (footsteps[0] the support foot) for the schedule of
/// data.step_elapsed.
void write_plan(Plan& plan, const ProblemBuilder& b, const PeriodData& data, const Eigen::VectorXd& x,
                const RobotState& s, int horizon, const PlannerConfig& cfg);

/// Standing still on the support foot: constant samples, zero jerk, and the
/// support foot kept for one more step from now (the sim and any robot
/// follow footsteps[0].duration), so the robot never has to step from rest
/// with its CoM over one foot.
void write_hold_plan(Plan& plan, const PeriodData& data, const RobotState& s, const PlannerConfig& cfg);

/// Maximal collision delay (definition 4) of the solution x (physical
/// units): the first sample whose collision rows stay violated, with the
/// predicted collision velocities. No collision: delay -1, velocities 0.
void write_collision_report(Plan& plan, const ProblemBuilder& b, const PeriodData& data, const Eigen::VectorXd& x,
                            int horizon, double tau);

/// The rest of `earlier` from the state `s` on (its samples from s.stamp,
/// the footsteps not yet over). False, and `plan` untouched, when `earlier`
/// has less than two samples left.
bool follow_plan(Plan& plan, const Plan& earlier, const RobotState& s, double tau);

/// The plan ends at rest and capturable: at its last sample no velocity, no
/// acceleration (the CoP under the CoM) and the capture point in the foot
/// on the ground then. A plan without samples does not.
bool ends_at_rest(const Plan& plan, const RobotParams& robot);

/// The robot's state at plan.samples[i] (0 < i < samples.size()) if it
/// follows the plan: that sample's CoM state, the footstep on the ground at
/// its time (the last one started by then) and the time since it touched
/// down; seq and stamp are the plan's state_seq and the sample's time.
RobotState state_at_sample(const Plan& plan, int i);

/// At rest: no velocity, no acceleration (so the CoP is under the CoM), the
/// CoM over the support foot.
bool at_rest(const RobotState& s, const RobotParams& robot);

/// Adds the solve `r` to the plan's statistics (one more solve, its
/// iterations and active-set changes, the largest of one solve), sets its
/// level count and the time since t0.
void add_solve_stats(Plan& plan, const solver::Result& r, Clock::time_point t0);

}  // namespace safewalk::planner
