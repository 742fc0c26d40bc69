#include "plan_output.hpp"

#include "model.hpp"
#include "vec2.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::planner {
namespace {
constexpr double kMsPerSecond = 1e3;
constexpr double kRestTolerance = 1e-3;  // m/s, m/s^2: speed and acceleration "zero" at rest
constexpr double kTimeEpsilon = 1e-9;    // s: a footstep ending this close to now is over
constexpr double kViolationTolerance = 1e-6;  // m: a collision row counts as met below this
}  // namespace

double elapsed_ms(Clock::time_point t0) {
  return kMsPerSecond * std::chrono::duration<double>(Clock::now() - t0).count();
}

void start_plan(Plan& plan, const RobotState& s, const PlannerConfig& cfg) {
  plan.state_seq = s.seq;
  plan.stamp = s.stamp;
  plan.strategy = to_string(cfg.strategy);
  plan.tau = cfg.mpc.tau;
  plan.message.clear();
  plan.collision_delay = -1;
  plan.collision_velocity_robot = plan.collision_velocity_person = 0.0;
  plan.obstacle_clearance = kNoObstacleClearance;
  plan.stats = SolveStats{};
  plan.samples.clear();
  plan.footsteps.clear();
  plan.stop_samples.clear();
  plan.stop_footsteps.clear();
}

void write_plan(Plan& plan, const ProblemBuilder& b, const PeriodData& data, const Eigen::VectorXd& x,
                const RobotState& s, int horizon, const PlannerConfig& cfg) {
  const int N = cfg.mpc.horizon_samples;
  const double T = cfg.mpc.step_duration();
  const Prediction& P = b.prediction();
  const double w2 = cfg.robot.omega() * cfg.robot.omega();
  plan.samples.resize(horizon + 1);
  for (int i = 0; i <= horizon; ++i) {
    PlanSample& ps = plan.samples[i];
    ps.time = s.stamp + i * cfg.mpc.tau;
    const auto ux = x.segment(0, N), uy = x.segment(N, N);
    ps.com = {P.F_pos.row(i).dot(data.x0x) + P.G_pos.row(i).dot(ux), P.F_pos.row(i).dot(data.x0y) + P.G_pos.row(i).dot(uy)};
    ps.com_velocity = {P.F_vel.row(i).dot(data.x0x) + P.G_vel.row(i).dot(ux),
                       P.F_vel.row(i).dot(data.x0y) + P.G_vel.row(i).dot(uy)};
    ps.com_acceleration = {P.F_acc.row(i).dot(data.x0x) + P.G_acc.row(i).dot(ux),
                           P.F_acc.row(i).dot(data.x0y) + P.G_acc.row(i).dot(uy)};
    ps.cop = ps.com - ps.com_acceleration / w2;
    ps.jerk = i < horizon ? Vec2(ux(i), uy(i)) : Vec2::Zero();
  }
  const double phase = data.step_elapsed;  // the schedule this plan was built with
  const int used = b.foot_at(horizon, phase);
  plan.footsteps.resize(used + 1);
  for (int j = 0; j <= used; ++j) {
    Footstep& f = plan.footsteps[j];
    f.position = j == 0 ? s.support.position : Vec2(x(b.step_var(j, 0)), x(b.step_var(j, 1)));
    f.theta = s.support.theta;
    f.side = (j % 2 == 0) ? s.support.side : other(s.support.side);
    f.start_time = j == 0 ? s.stamp - s.step_elapsed : s.stamp - phase + j * T;
    f.duration = j == 0 ? s.step_elapsed + (T - phase) : T;
  }
}

void write_hold_plan(Plan& plan, const PeriodData& data, const RobotState& s, const PlannerConfig& cfg) {
  const int N = cfg.mpc.horizon_samples;
  const double T = cfg.mpc.step_duration();
  // Zero jerk from the measured state (at rest to within at_rest()'s
  // thresholds), so samples[0] is exactly the state answered.
  const double w2 = cfg.robot.omega() * cfg.robot.omega();
  AxisState x = data.x0x, y = data.x0y;
  plan.samples.resize(N + 1);
  for (int i = 0; i <= N; ++i) {
    PlanSample& ps = plan.samples[i];
    ps.time = s.stamp + i * cfg.mpc.tau;
    ps.com = {x(0), y(0)};
    ps.com_velocity = {x(1), y(1)};
    ps.com_acceleration = {x(2), y(2)};
    ps.cop = ps.com - ps.com_acceleration / w2;
    ps.jerk.setZero();
    x = integrate(x, 0.0, cfg.mpc.tau);
    y = integrate(y, 0.0, cfg.mpc.tau);
  }
  plan.footsteps.assign(1, s.support);
  plan.footsteps[0].start_time = s.stamp - s.step_elapsed;
  plan.footsteps[0].duration = s.step_elapsed + T;
}

void write_collision_report(Plan& plan, const ProblemBuilder& b, const PeriodData& data, const Eigen::VectorXd& x,
                            int horizon, double tau) {
  const int N = b.horizon();
  plan.collision_delay = -1;
  plan.collision_velocity_robot = 0.0;
  plan.collision_velocity_person = 0.0;
  const Prediction& P = b.prediction();
  for (int i = 1; i <= horizon; ++i) {
    int k = -1;
    if (b.collision_violation(data, x, i, &k) <= kViolationTolerance || k < 0) continue;
    plan.collision_delay = i;
    const PredictedPerson& p = data.people[k];
    const Vec2 c(P.F_pos.row(i).dot(data.x0x) + P.G_pos.row(i).dot(x.segment(0, N)),
                 P.F_pos.row(i).dot(data.x0y) + P.G_pos.row(i).dot(x.segment(N, N)));
    const Vec2 cd(P.F_vel.row(i).dot(data.x0x) + P.G_vel.row(i).dot(x.segment(0, N)),
                  P.F_vel.row(i).dot(data.x0y) + P.G_vel.row(i).dot(x.segment(N, N)));
    const Vec2 m = p.position + i * tau * p.velocity;
    const Vec2 n = unit_or(m - c, -p.normals[i]);  // robot -> person
    plan.collision_velocity_robot = n.dot(cd);
    plan.collision_velocity_person = -n.dot(p.velocity);
    break;
  }
}

bool follow_plan(Plan& plan, const Plan& earlier, const RobotState& s, double tau) {
  const int k = static_cast<int>(std::lround((s.stamp - earlier.samples.front().time) / tau));
  if (k < 0 || k >= static_cast<int>(earlier.samples.size()) - 1) return false;
  plan.samples.assign(earlier.samples.begin() + k, earlier.samples.end());
  plan.footsteps.clear();
  for (const Footstep& f : earlier.footsteps)
    if (f.start_time + f.duration > s.stamp + kTimeEpsilon) plan.footsteps.push_back(f);
  return true;
}

namespace {
// `point` within the foot's rectangle (length along its yaw, width across).
bool in_foot(const Vec2& point, const Footstep& foot, const RobotParams& robot) {
  const double ct = std::cos(foot.theta), st = std::sin(foot.theta);
  const Vec2 d = point - foot.position;
  return std::abs(ct * d.x() + st * d.y()) <= 0.5 * robot.foot_length &&
         std::abs(-st * d.x() + ct * d.y()) <= 0.5 * robot.foot_width;
}
}  // namespace

bool at_rest(const RobotState& s, const RobotParams& robot) {
  if (s.com_velocity.norm() > kRestTolerance || s.com_acceleration.norm() > kRestTolerance) return false;
  return in_foot(s.com, s.support, robot);
}

RobotState state_at_sample(const Plan& plan, int i) {
  const PlanSample& ps = plan.samples[static_cast<std::size_t>(i)];
  RobotState s;
  s.seq = plan.state_seq;
  s.stamp = ps.time;
  s.com = ps.com;
  s.com_velocity = ps.com_velocity;
  s.com_acceleration = ps.com_acceleration;
  if (!plan.footsteps.empty()) s.support = plan.footsteps.front();
  for (const Footstep& f : plan.footsteps)
    if (f.start_time <= ps.time + kTimeEpsilon) s.support = f;
  s.step_elapsed = std::max(0.0, ps.time - s.support.start_time);
  return s;
}

bool ends_at_rest(const Plan& plan, const RobotParams& robot) {
  if (plan.samples.empty() || plan.footsteps.empty()) return false;
  const RobotState last = state_at_sample(plan, static_cast<int>(plan.samples.size()) - 1);
  if (last.com_velocity.norm() > kRestTolerance || last.com_acceleration.norm() > kRestTolerance) return false;
  return in_foot(last.com + last.com_velocity / robot.omega(), last.support, robot);
}

void add_solve_stats(Plan& plan, const solver::Result& r, Clock::time_point t0) {
  const auto iterations = static_cast<std::uint32_t>(r.info.iterations);
  const auto changes = static_cast<std::uint32_t>(r.info.active_set_changes);
  plan.stats.iterations += iterations;
  plan.stats.active_set_changes += changes;
  ++plan.stats.solves;
  plan.stats.iterations_max = std::max(plan.stats.iterations_max, iterations);
  plan.stats.active_set_changes_max = std::max(plan.stats.active_set_changes_max, changes);
  plan.stats.levels = static_cast<std::uint32_t>(r.squared_norm.size());
  plan.stats.solve_ms = elapsed_ms(t0);
}

}  // namespace safewalk::planner
