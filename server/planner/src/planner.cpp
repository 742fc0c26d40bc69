#include "safewalk/planner/planner.hpp"

#include "safewalk/obstacles/obstacle_query.hpp"
#include "safewalk/planner/problem.hpp"
#include "validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>

namespace safewalk::planner {
namespace {

constexpr double kViolationTolerance = 1e-6;  // m: a hard row counts as met below this

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Vec2 unit_or(const Vec2& v, const Vec2& fallback) {
  const double n = v.norm();
  return n > 1e-9 ? Vec2(v / n) : fallback;
}

}  // namespace

// One hierarchy's problem with its solver and warm-start memory.
struct Slot {
  std::unique_ptr<ProblemBuilder> builder;
  solver::LexLsSolver solver;
  solver::ActiveSet warm_set;
  Eigen::VectorXd warm_x;
  // Active-set memory of the last solve, indexed by (sample, kind, slot).
  std::vector<solver::Bound> memory;
  bool has_memory = false;
  Eigen::VectorXd shift_buffer;    // scratch of prepare_warm_start
  double memory_stamp = 0.0;       // state stamp of the remembered solve
  double memory_step_start = 0.0;  // start time of its support foot
  Slot(const PlannerConfig& c, Hierarchy h, int persons)
      : builder(std::make_unique<ProblemBuilder>(c, h, persons)), solver(c.solver) {
    const auto& p = builder->problem();
    warm_set.rows.resize(p.levels.size());
    warm_set.bounds.resize(p.levels.size());
    for (std::size_t l = 0; l < p.levels.size(); ++l) {
      warm_set.rows[l].assign(p.levels[l].A.rows(), solver::Bound::Inactive);
      warm_set.bounds[l].assign(p.levels[l].x_lb.size(), solver::Bound::Inactive);
    }
    warm_x = Eigen::VectorXd::Zero(builder->num_variables());
    shift_buffer = warm_x;
    memory.assign(index(builder->horizon() + 1, kNumRowKinds, 0) + 1, solver::Bound::Inactive);
  }
  int index(int sample, int kind, int slot) const {
    return (sample * kNumRowKinds + kind) * std::max(1, builder->person_slots() + 1) + slot;
  }
};

struct Planner::Impl {
  PlannerConfig cfg;
  std::shared_ptr<const obstacles::ObstacleMap> map;
  int N = 0;
  double T = 0.8;

  bool has_goal = false;
  WalkGoal goal;
  CrowdObservation crowd;
  std::string pending_rejection;  // reason of the last rejected goal/crowd

  // Person slots: stable across periods (ids), so that warm starts carry.
  int person_capacity = 0;  // person slots (rows); grows, doubling, with the crowd in view
  std::vector<std::uint32_t> slot_ids;
  std::vector<bool> slot_used;

  std::map<Hierarchy, std::unique_ptr<Slot>> slots;
  PeriodData data;

  // Static obstacles: one query object (own buffers), the points it is asked
  // about and the previous normals (fallback inside obstacles).
  std::unique_ptr<obstacles::ObstacleQuery> obstacle_query;
  std::vector<Vec2> obstacle_points, obstacle_fallback, plan_points;
  std::vector<obstacles::Halfspace> obstacle_out;

  Plan plan;
  Plan previous;        // last published plan (normals, warm start, shift)
  bool has_previous = false;
  Plan last_feasible;   // last plan whose hard level held (emergency stop)
  bool has_last_feasible = false;
  std::uint64_t plan_count = 0;

  Impl(const PlannerConfig& c, std::shared_ptr<const obstacles::ObstacleMap> m) : cfg(c), map(std::move(m)) {
    if (auto e = cfg.validate(); !e.empty()) throw ConfigError(e);
    N = cfg.mpc.horizon_samples;
    T = cfg.mpc.step_duration();
    data.velocity_ref.assign(N + 1, Vec2::Zero());
    data.obstacles.assign(N + 1, SampleHalfspace{});
    resize_people(person_capacity);
    if (map) {
      obstacles::QuerySettings qs;
      qs.radius = cfg.robot.obstacle_radius;
      obstacle_query = std::make_unique<obstacles::ObstacleQuery>(map, qs);
      obstacle_points.assign(N + 1, Vec2::Zero());
      obstacle_fallback.assign(N + 1, Vec2::Zero());
      obstacle_out.assign(N + 1, obstacles::Halfspace{});
      plan_points.reserve(N + 1);
    }
  }

  // Separating halfspaces against static obstacles (appendix C's idea): each
  // sample's nearest obstacle point, seen from the previous plan's CoM at the
  // same time (the current CoM for the first plan).
  void obstacle_halfspaces(const RobotState& s) {
    for (auto& h : data.obstacles) h.active = false;
    if (!obstacle_query) return;
    for (int i = 1; i <= N; ++i) {
      obstacle_points[i] = previous_com_at(s.stamp + i * cfg.mpc.tau, s.com);
      obstacle_fallback[i] = data.obstacles[i].normal;
    }
    obstacle_query->halfspaces(obstacle_points.data() + 1, N, obstacle_out.data() + 1, obstacle_fallback.data() + 1);
    for (int i = 1; i <= N; ++i) {
      const obstacles::Halfspace& h = obstacle_out[i];
      data.obstacles[i].active = h.active();
      data.obstacles[i].normal = h.normal;
      data.obstacles[i].offset = h.offset;
    }
  }

  // FCL check of the plan about to be published; false when it touches.
  bool verify_plan(std::string* why) {
    if (!obstacle_query || plan.samples.empty()) return true;
    plan_points.clear();
    for (const PlanSample& p : plan.samples) plan_points.push_back(p.com);
    const obstacles::Clearance c = obstacle_query->verify(plan_points.data(), static_cast<int>(plan_points.size()));
    plan.obstacle_clearance = c.clearance;
    if (c.status != obstacles::ClearanceStatus::Contact) return true;
    std::ostringstream m;
    m << "plan rejected by the obstacle check: sample " << c.worst << " is " << -c.clearance
      << " m into a static obstacle";
    *why = m.str();
    return false;
  }

  void resize_people(int capacity) {
    person_capacity = capacity;
    slot_ids.assign(capacity, 0);
    slot_used.assign(capacity, false);
    data.people.assign(capacity, PredictedPerson{});
    for (auto& p : data.people) p.normals.assign(N + 1, Vec2(-1.0, 0.0));
    slots.clear();  // rebuilt with the new number of rows
  }

  Slot& slot_for(Hierarchy h) {
    auto it = slots.find(h);
    if (it == slots.end()) {
      // The passive-safety strategies solve Hierarchy 3 only to date the
      // alarm (the maximal collision delay, definition 4). It keeps the
      // thesis's (7.54) there, without the rest state: with it, no plan
      // could escape while stopping, and every infeasible Hierarchy 1 (most
      // of them clear as the person passes) would be reported as a predicted
      // collision (false alarms 21 -> 62 of 100 crowds, first alarms long
      // before the failure: figure 8.1's anticipation no longer saturating
      // at H).
      PlannerConfig c = cfg;
      if (h == Hierarchy::TimeMitigation && hierarchy_of(cfg.strategy) == Hierarchy::PassiveSafety)
        c.mpc.terminal_rest = false;
      it = slots.emplace(h, std::make_unique<Slot>(c, h, person_capacity)).first;
    }
    return *it->second;
  }

  // ---- per-period data --------------------------------------------------------

  // Previous plan's predicted CoM at absolute time t (its last sample beyond).
  Vec2 previous_com_at(double t, const Vec2& fallback) const {
    if (!has_previous || previous.samples.empty()) return fallback;
    const double k = (t - previous.samples.front().time) / cfg.mpc.tau;
    const int idx = std::clamp(static_cast<int>(std::lround(k)), 0, static_cast<int>(previous.samples.size()) - 1);
    return previous.samples[idx].com;
  }

  void predict_people(const RobotState& s) {
    const double dp = crowd.position_uncertainty >= 0 ? crowd.position_uncertainty : cfg.crowd.position_uncertainty;
    const double dv = crowd.velocity_uncertainty >= 0 ? crowd.velocity_uncertainty : cfg.crowd.velocity_uncertainty;
    data.position_uncertainty = dp;
    data.velocity_uncertainty = dv;
    // Who is in the field of view (4.3): the body intersects the FoV disc.
    int in_view = 0;
    for (const Person& p : crowd.people) {
      const double r = p.radius > 0 ? p.radius : cfg.robot.person_radius;
      if ((p.position - s.com).norm() <= cfg.crowd.fov + r) ++in_view;
    }
    if (in_view > person_capacity) {
      int cap = person_capacity;
      while (cap < in_view) cap = std::max(2 * cap, 4);
      resize_people(std::min(cap, std::max(cfg.crowd.max_people, 1)));
    }
    // Keep slots of people still in view, free the others.
    std::vector<bool>& keep = scratch_keep;
    keep.assign(person_capacity, false);
    const double dt = crowd.stamp - s.stamp;  // observation time relative to the state
    for (const Person& p : crowd.people) {
      const double r = p.radius > 0 ? p.radius : cfg.robot.person_radius;
      const Vec2 pos_now = p.position - dt * p.velocity;  // bring to the state's time
      if ((pos_now - s.com).norm() > cfg.crowd.fov + r) continue;
      int slot = -1;
      for (int k = 0; k < person_capacity; ++k)
        if (slot_used[k] && slot_ids[k] == p.id && !keep[k]) { slot = k; break; }
      const bool seen_before = slot >= 0;
      if (slot < 0)
        for (int k = 0; k < person_capacity; ++k)
          if (!slot_used[k] && !keep[k]) { slot = k; break; }
      if (slot < 0) continue;  // capacity bound by max_people
      keep[slot] = true;
      slot_used[slot] = true;
      slot_ids[slot] = p.id;
      PredictedPerson& q = data.people[slot];
      q.active = true;
      q.id = p.id;
      q.position = pos_now;
      q.velocity = p.velocity;
      q.radius = r;
      // Normals (C.7): from the previous plan's CoM at the same time; a person
      // seen for the first time (or the first plan) uses the current normal,
      // and so does a sample beyond the previous plan's end (its last CoM
      // stands for it) that is in the disc. A sample where the previous plan
      // itself entered the person's predicted disc (a mitigating plan may)
      // cannot use the previous CoM: it can be on the far side of the person,
      // and its normal would push the robot through the person instead of
      // away. There the current CoM stands for c_i, against the person's
      // prediction m_i at that sample: normal(c_0 - m_i). (normal(c_0 - m_0),
      // used before, linearized a person walking past the robot as if they
      // stayed beside it.)
      const Vec2 current = unit_or(s.com - pos_now, Vec2(-1.0, 0.0));
      for (int i = 1; i <= N; ++i) {
        const double t = i * cfg.mpc.tau;
        const Vec2 m = pos_now + t * p.velocity;
        q.normals[i] = current;
        if (!seen_before || !has_previous || previous.samples.empty()) continue;
        const Vec2 c_prev = previous_com_at(s.stamp + t, s.com);
        const double D = cfg.robot.robot_radius + r + dp + dv * t + cfg.crowd.safety_margin;
        const bool covered = s.stamp + t <= previous.samples.back().time + 1e-9;  // else: its last sample
        if ((c_prev - m).norm() >= D) q.normals[i] = unit_or(c_prev - m, current);
        else if (covered) q.normals[i] = unit_or(s.com - m, current);
      }
    }
    for (int k = 0; k < person_capacity; ++k) {
      if (!keep[k]) {
        slot_used[k] = false;
        data.people[k].active = false;
      }
    }
  }
  std::vector<bool> scratch_keep;
  double now_stamp = 0.0, now_step_start = 0.0;  // the state being planned

  // Reference velocity per sample, and whether the robot is stopping.
  bool set_velocity_reference(const RobotState& s) {
    bool stopping = false;
    for (int i = 0; i <= N; ++i) data.velocity_ref[i].setZero();
    if (!has_goal) return false;
    switch (goal.mode) {
      case GoalMode::Velocity:
        for (int i = 1; i <= N; ++i) data.velocity_ref[i] = goal.velocity;
        break;
      case GoalMode::Stop: stopping = true; break;
      case GoalMode::Position: {
        const double vmax = goal.max_speed > 0 ? goal.max_speed : cfg.goal.default_max_speed;
        if ((goal.position - s.com).norm() < cfg.goal.position_tolerance) {
          stopping = true;
          break;
        }
        for (int i = 1; i <= N; ++i) {
          const Vec2 c = previous_com_at(s.stamp + i * cfg.mpc.tau, s.com);
          const Vec2 e = goal.position - c;
          const double dist = e.norm();
          const double speed = std::min(vmax, dist / cfg.goal.approach_time);
          data.velocity_ref[i] = dist > 1e-9 ? Vec2(e / dist * speed) : Vec2::Zero();
        }
        break;
      }
    }
    return stopping;
  }

  // ---- solving ----------------------------------------------------------------

  void forget_plans() {
    has_previous = has_last_feasible = false;
    resize_people(0);  // fresh slots and solver memory
  }

  // Equivalent elapsed time of a T-long step: T minus the time left on the
  // foot; negative while the robot settles on its foot (the foot lasts longer).
  double phase_of(const RobotState& s) const {
    return std::clamp(T - (s.support.duration - s.step_elapsed), settle_phase(), T - cfg.mpc.tau);
  }
  // Phase that keeps the support foot beyond the horizon.
  double settle_phase() const { return T - (N + 1) * cfg.mpc.tau; }

  // At rest: no velocity, no acceleration (so the CoP is under the CoM), the
  // CoM in the support foot.
  bool at_rest(const RobotState& s) const {
    if (s.com_velocity.norm() > 1e-3 || s.com_acceleration.norm() > 1e-3) return false;
    const double ct = std::cos(s.support.theta), st = std::sin(s.support.theta);
    const Vec2 d = s.com - s.support.position;
    return std::abs(ct * d.x() + st * d.y()) <= 0.5 * cfg.robot.foot_length &&
           std::abs(-st * d.x() + ct * d.y()) <= 0.5 * cfg.robot.foot_width;
  }

  // Standing still on the support foot: constant samples, zero jerk, and the
  // support foot kept for one more step from now (the sim and any robot
  // follow footsteps[0].duration), so the robot never has to step from rest
  // with its CoM over one foot.
  void write_hold_plan(const RobotState& s) {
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

  // Shift of the previous plan to this state, in samples (1 in lockstep).
  int shift_samples(const RobotState& s) const {
    if (!has_previous || previous.samples.empty()) return -1;
    return static_cast<int>(std::lround((s.stamp - previous.samples.front().time) / cfg.mpc.tau));
  }

  void prepare_warm_start(Slot& sl, int shift, int foot_shift) {
    ProblemBuilder& b = *sl.builder;
    const int n = b.num_variables();
    if (!sl.has_memory || shift < 0 || shift > N) {
      for (auto& lv : sl.warm_set.rows) std::fill(lv.begin(), lv.end(), solver::Bound::Inactive);
      sl.warm_x.setZero();
      return;
    }
    const auto& tags = b.tags();
    for (std::size_t l = 0; l < tags.size(); ++l)
      for (std::size_t r = 0; r < tags[l].size(); ++r) {
        const RowTag& t = tags[l][r];
        const int from = t.sample + shift;
        sl.warm_set.rows[l][r] = (t.sample == 0 || from <= N) ? sl.memory[sl.index(t.sample == 0 ? 0 : from, t.kind, t.slot)]
                                                             : solver::Bound::Inactive;
      }
    // x: jerks shifted by `shift` samples, footsteps by the number of steps taken.
    Eigen::VectorXd& x = sl.warm_x;
    Eigen::VectorXd& old = sl.shift_buffer;  // sized once: no allocation per period
    old = x;
    for (int axis = 0; axis < 2; ++axis)
      for (int i = 0; i < N; ++i) x(axis * N + i) = old(axis * N + std::min(i + shift, N - 1));
    const int J = b.footstep_variables();
    for (int axis = 0; axis < 2; ++axis)
      for (int j = 1; j <= J; ++j) x(b.step_var(j, axis)) = old(b.step_var(std::min(j + foot_shift, J), axis));
    (void)n;
  }

  void remember(Slot& sl, const solver::Result& r) {
    const auto& tags = sl.builder->tags();
    for (std::size_t l = 0; l < tags.size() && l < r.active_set.rows.size(); ++l)
      for (std::size_t k = 0; k < tags[l].size() && k < r.active_set.rows[l].size(); ++k) {
        const RowTag& t = tags[l][k];
        sl.memory[sl.index(t.sample, t.kind, t.slot)] = r.active_set.rows[l][k];
      }
    sl.warm_x = r.x;
    sl.has_memory = true;
    sl.memory_stamp = now_stamp;
    sl.memory_step_start = now_step_start;
  }

  // Warm start of a slot from its own last solve (a slot may sit unused
  // while another hierarchy plans): shifted by the samples and the steps
  // elapsed since then.
  const solver::Result& solve(Slot& sl, int active_horizon, int /*shift*/, int /*foot_shift*/) {
    data.active_horizon = active_horizon;
    sl.builder->build(data);
    const int shift = sl.has_memory ? static_cast<int>(std::lround((now_stamp - sl.memory_stamp) / cfg.mpc.tau)) : -1;
    const int foot_shift =
        sl.has_memory ? std::max(0, static_cast<int>(std::lround((now_step_start - sl.memory_step_start) / T))) : 0;
    prepare_warm_start(sl, shift, foot_shift);
    solver::WarmStart ws{&sl.warm_set, &sl.warm_x};
    const solver::Result& r = sl.solver.solve(sl.builder->problem(), ws);
    return r;
  }

  bool usable(const solver::Result& r) const {
    return r.info.status == solver::Status::Solved || r.info.status == solver::Status::MaxIterations ||
           r.info.status == solver::Status::TimeLimit;
  }

  // ---- plan output ------------------------------------------------------------

  // The solution in physical units (jerks in m/s^3), in a reused buffer.
  Eigen::VectorXd x_physical;
  const Eigen::VectorXd& phys(const ProblemBuilder& b, const Eigen::VectorXd& x) {
    b.physical(x, x_physical);
    return x_physical;
  }

  void write_plan_from(const ProblemBuilder& b, const Eigen::VectorXd& x, const RobotState& s, int horizon) {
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

  // Passive safety: follow the last safe plan (its horizon shrinks). Returns
  // false when there is none left to follow.
  bool follow_last_feasible(const RobotState& s) {
    if (!has_last_feasible) return false;
    const auto& L = last_feasible;
    const int k = static_cast<int>(std::lround((s.stamp - L.samples.front().time) / cfg.mpc.tau));
    if (k < 0 || k >= static_cast<int>(L.samples.size()) - 1) return false;
    plan.samples.assign(L.samples.begin() + k, L.samples.end());
    plan.footsteps.clear();
    for (const Footstep& f : L.footsteps)
      if (f.start_time + f.duration > s.stamp + 1e-9) plan.footsteps.push_back(f);
    return true;
  }

  // Maximal collision delay (definition 4) of the solution x: the first sample
  // whose collision rows stay violated, with the predicted collision velocities.
  void collision_report(const ProblemBuilder& b, const Eigen::VectorXd& x, const RobotState& s, int horizon) {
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
      const Vec2 m = p.position + i * cfg.mpc.tau * p.velocity;
      const Vec2 n = unit_or(m - c, -p.normals[i]);  // robot -> person
      plan.collision_velocity_robot = n.dot(cd);
      plan.collision_velocity_person = -n.dot(p.velocity);
      break;
    }
    (void)s;
  }

  void fill_stats(const solver::Result& r, int levels, std::chrono::steady_clock::time_point t0) {
    plan.stats.iterations += static_cast<std::uint32_t>(r.info.iterations);
    plan.stats.active_set_changes += static_cast<std::uint32_t>(r.info.active_set_changes);
    plan.stats.levels = static_cast<std::uint32_t>(levels);
    plan.stats.solve_ms = 1e3 * seconds_since(t0);
  }

  const Plan& run(const RobotState& s) {
    const auto t0 = std::chrono::steady_clock::now();
    plan.state_seq = s.seq;
    plan.stamp = s.stamp;
    plan.strategy = to_string(cfg.strategy);
    plan.tau = cfg.mpc.tau;
    plan.message.clear();
    plan.collision_delay = -1;
    plan.collision_velocity_robot = plan.collision_velocity_person = 0.0;
    plan.obstacle_clearance = 1e9;
    plan.stats = SolveStats{};
    plan.samples.clear();
    plan.footsteps.clear();

    if (std::string why = validate_state(s, cfg); !why.empty()) {
      plan.status = PlanStatus::InvalidInput;
      plan.message = why;
      plan.stats.solve_ms = 1e3 * seconds_since(t0);
      return plan;
    }

    // A robot whose clock went back started a new session: forget the
    // previous plans (warm start, normals, emergency plan), keep goal/crowd.
    if (has_previous && s.stamp < previous.stamp - 1e-9) forget_plans();

    now_stamp = s.stamp;
    now_step_start = s.stamp - s.step_elapsed;
    data.x0x = AxisState(s.com.x(), s.com_velocity.x(), s.com_acceleration.x());
    data.x0y = AxisState(s.com.y(), s.com_velocity.y(), s.com_acceleration.y());
    data.support = s.support;
    // Phase of the fixed step schedule: the time left on the support foot
    // decides when the next foot lands (a held support lasts longer than T).
    data.step_elapsed = phase_of(s);
    predict_people(s);
    const bool stopping = set_velocity_reference(s);
    data.stopping = stopping || !has_goal;
    obstacle_halfspaces(s);

    // Nothing to do and nobody around: a robot at rest stands still.
    bool anyone = false;
    for (const auto& p : data.people) anyone |= p.active;
    if ((!has_goal || stopping) && !anyone && at_rest(s)) {
      write_hold_plan(s);
      has_last_feasible = false;
      plan.status = has_goal ? PlanStatus::Stopping : PlanStatus::NoGoal;
      plan.message = "standing still";
      std::string why;
      verify_plan(&why);
      return finish(s, t0);
    }

    const int shift = shift_samples(s);
    int foot_shift = 0;
    if (has_previous && !previous.footsteps.empty())
      foot_shift = static_cast<int>(std::lround(((s.stamp - s.step_elapsed) - previous.footsteps.front().start_time) / T));
    foot_shift = std::max(0, foot_shift);

    // A robot that is to stop and is slow settles on its support foot: the
    // schedule keeps that foot for the whole horizon (no more steps), so it
    // can come to rest over it instead of swaying from foot to foot. When that
    // is not feasible (the CoM is heading for the other foot), the normal
    // schedule is used.
    const bool settle = data.stopping && s.com_velocity.norm() < cfg.goal.settle_speed;
    bool emergency = true;
    std::string detail;
    for (int attempt = settle ? 0 : 1; attempt < 2 && emergency; ++attempt) {
      data.step_elapsed = attempt == 0 ? settle_phase() : phase_of(s);
      detail.clear();
      emergency = solve_strategy(s, shift, foot_shift, detail, t0);
    }

    if (!emergency) {
      std::string why;
      if (!verify_plan(&why)) {
        emergency = true;
        detail = why;
      }
    }
    if (emergency) {
      const int delay = plan.collision_delay;
      const double vr = plan.collision_velocity_robot, vp = plan.collision_velocity_person;
      if (follow_last_feasible(s)) {
        plan.status = PlanStatus::EmergencyStop;
      } else if (at_rest(s)) {
        // Passive safety at its end: stand still until walking is safe again.
        write_hold_plan(s);
        has_last_feasible = false;
        plan.status = PlanStatus::EmergencyStop;
        detail = detail.empty() ? "standing still" : detail + "; standing still";
      } else if (!stand_still(s)) {
        plan.status = PlanStatus::SolverFailure;
        plan.message = "no safe plan and no previous plan to follow" + (detail.empty() ? "" : ": " + detail) +
                       "; " + stand_detail;
        plan.stats.solve_ms = 1e3 * seconds_since(t0);
        return finish(s, t0);
      } else {
        plan.status = PlanStatus::EmergencyStop;
      }
      plan.collision_delay = delay;
      plan.collision_velocity_robot = vr;
      plan.collision_velocity_person = vp;
      // The clearance reported is that of the samples actually sent.
      std::string contact;
      plan.obstacle_clearance = 1e9;
      if (!verify_plan(&contact)) detail = detail.empty() ? contact : detail + "; " + contact;
      std::ostringstream msg;
      msg << "emergency stop: following the last safe plan";
      if (delay >= 0) msg << "; collision predicted in " << delay << " samples";
      if (!detail.empty()) msg << "; " << detail;
      plan.message = msg.str();
    } else {
      has_last_feasible = true;
      last_feasible = plan;
      if (plan.collision_delay >= 0) plan.status = PlanStatus::CollisionMitigation;
      else if (!has_goal) plan.status = PlanStatus::NoGoal;
      else if (stopping) plan.status = PlanStatus::Stopping;
      else plan.status = PlanStatus::Walking;
      plan.message = detail;
      if (plan.collision_delay >= 0)
        plan.message = "collision predicted in " + std::to_string(plan.collision_delay) + " samples; mitigating" +
                       (detail.empty() ? "" : "; " + detail);
    }
    return finish(s, t0);
  }

  // Solves the strategy's hierarchy for the period; writes the plan and
  // returns false, or returns true when the plan is not safe to follow.
  bool solve_strategy(const RobotState& s, int shift, int foot_shift, std::string& detail,
                      std::chrono::steady_clock::time_point t0) {
    Hierarchy h = hierarchy_of(cfg.strategy);
    // Nobody in view: Hierarchy 3's N collision levels are empty, and the
    // two-level problem {F, O} > objectives has exactly the same solution.
    if (h == Hierarchy::TimeMitigation) {
      bool anyone = false;
      for (const auto& p : data.people) anyone |= p.active;
      if (!anyone) h = Hierarchy::Plain;
    }
    bool emergency = false;
    if (h == Hierarchy::PassiveSafety) {
      Slot& sl = slot_for(h);
      const int n_min = cfg.strategy == Strategy::DeferrableStop ? cfg.mpc.min_horizon_samples : N;
      bool found = false;
      for (int Na = N; Na >= n_min; --Na) {
        const solver::Result& r = solve(sl, Na, shift, foot_shift);
        fill_stats(r, static_cast<int>(r.squared_norm.size()), t0);
        if (!usable(r)) continue;
        if (sl.builder->level_violation(r.x, 0) <= kViolationTolerance) {
          remember(sl, r);
          write_plan_from(*sl.builder, phys(*sl.builder, r.x), s, Na);
          found = true;
          if (Na < N) detail = "horizon shortened to " + std::to_string(Na) + " samples (deferrable stop)";
          break;
        }
      }
      if (!found) {
        emergency = true;
        // The alarm: how far ahead the collision is, from the hierarchy of time.
        Slot& diag = slot_for(Hierarchy::TimeMitigation);
        const solver::Result& r = solve(diag, N, shift, foot_shift);
        fill_stats(r, static_cast<int>(r.squared_norm.size()), t0);
        if (usable(r)) {
          remember(diag, r);
          collision_report(*diag.builder, phys(*diag.builder, r.x), s, N);
        }
      }
    } else {
      Slot& sl = slot_for(h);
      const solver::Result& r = solve(sl, N, shift, foot_shift);
      fill_stats(r, static_cast<int>(r.squared_norm.size()), t0);
      const bool hard_ok = usable(r) && hard_level_holds(*sl.builder, r.x);
      if (hard_ok) {
        remember(sl, r);
        write_plan_from(*sl.builder, phys(*sl.builder, r.x), s, N);
        collision_report(*sl.builder, phys(*sl.builder, r.x), s, N);
        if (h == Hierarchy::Relaxed || h == Hierarchy::CollisionFirst) {
          // These hierarchies trade the robot's feasibility for collisions:
          // say so when the plan does (it may not be walkable: a fall).
          RowTag t;
          const double v = sl.builder->feasibility_violation(r.x, &t);
          if (v > kViolationTolerance) {
            std::ostringstream m;
            m << "feasibility relaxed: " << to_string(RowKind(t.kind)) << " at sample " << t.sample << " violated by "
              << v << " (the plan may not be walkable)";
            detail = m.str();
          }
        }
      } else {
        emergency = true;
        if (!usable(r)) detail = std::string("solver: ") + solver::to_string(r.info.status);
      }
    }

    return emergency;
  }

  bool hard_level_holds(const ProblemBuilder& b, const Eigen::VectorXd& x) const {
    // Hierarchy 3: feasibility + obstacles + stop. Hierarchies 4 and 5 relax
    // feasibility by design; what they must never relax is the obstacle rows.
    if (b.hierarchy() == Hierarchy::TimeMitigation || b.hierarchy() == Hierarchy::Plain)
      return b.level_violation(x, 0) <= kViolationTolerance;
    return true;
  }

  // The last safe plan ran out: plan a stop ignoring people (passive safety:
  // the robot stands), still within every robot constraint.
  std::string stand_detail;
  bool stand_still(const RobotState& s) {
    for (auto& p : data.people) p.active = false;
    for (auto& v : data.velocity_ref) v.setZero();
    Slot& sl = slot_for(Hierarchy::PassiveSafety);
    const solver::Result& r = solve(sl, N, -1, 0);
    if (!usable(r) || sl.builder->level_violation(r.x, 0) > kViolationTolerance) {
      std::ostringstream m;
      RowTag t;
      const double v = sl.builder->level_violation(r.x, 0, &t);
      m << "stopping plan: solver " << solver::to_string(r.info.status) << ", feasibility violated by " << v
        << " m (" << to_string(RowKind(t.kind)) << " at sample " << t.sample << ")";
      stand_detail = m.str();
      return false;
    }
    write_plan_from(*sl.builder, phys(*sl.builder, r.x), s, N);
    has_last_feasible = true;
    last_feasible = plan;
    return true;
  }

  const Plan& finish(const RobotState& s, std::chrono::steady_clock::time_point t0) {
    (void)s;
    if (!pending_rejection.empty()) {
      plan.message = pending_rejection + (plan.message.empty() ? "" : "; " + plan.message);
      plan.status = PlanStatus::InvalidInput;
      pending_rejection.clear();
    }
    plan.stats.solve_ms = 1e3 * seconds_since(t0);
    previous = plan;
    has_previous = !plan.samples.empty();
    ++plan_count;
    return plan;
  }
};

Planner::Planner(const PlannerConfig& config, std::shared_ptr<const obstacles::ObstacleMap> map)
    : impl_(std::make_unique<Impl>(config, std::move(map))) {}
Planner::~Planner() = default;
Planner::Planner(Planner&&) noexcept = default;
Planner& Planner::operator=(Planner&&) noexcept = default;

std::string Planner::set_goal(const WalkGoal& goal) {
  std::string why = validate_goal(goal, impl_->cfg);
  if (!why.empty()) {
    impl_->pending_rejection = "goal rejected (previous goal kept): " + why;
    return why;
  }
  impl_->goal = goal;
  impl_->has_goal = true;
  return {};
}

std::string Planner::set_crowd(const CrowdObservation& crowd) {
  std::string why = validate_crowd(crowd, impl_->cfg);
  if (!why.empty()) {
    impl_->pending_rejection = "crowd rejected (previous observation kept): " + why;
    return why;
  }
  impl_->crowd = crowd;
  return {};
}

const Plan& Planner::plan(const RobotState& state) { return impl_->run(state); }

void Planner::reset() {
  // A fresh planner: same results as a newly constructed one. Assigned in
  // place, so that config() references stay valid across a reset.
  Impl fresh(impl_->cfg, impl_->map);
  *impl_ = std::move(fresh);
}

const PlannerConfig& Planner::config() const { return impl_->cfg; }

}  // namespace safewalk::planner
