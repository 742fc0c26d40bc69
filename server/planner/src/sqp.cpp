#include "sqp.hpp"

#include "periodic_guess.hpp"
#include "plan_output.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace safewalk::planner {
namespace {

constexpr double kMsPerSecond = 1e3;
constexpr double kDegrees = M_PI / 180.0;
// Algorithm 3: below this fraction of the configured width the box is a
// point, the fixed problem of the box's centre (so Safe SQP is never less
// feasible than fixed timing there).
constexpr double kCollapseFraction = 1e-3;
constexpr double kBoxShrink = 0.5;     // the box halves after a rejected iterate
// Algorithm 3's trust region (lines 17-31) with rho (6.42): halve below
// 1/4, double (capped at the configured width) above 3/4 with the answer on
// a side of the box, accept above eta (in [0, 1/4)).
constexpr double kShrinkBelow = 0.25;
constexpr double kGrowAbove = 0.75;
constexpr double kBoxGrowth = 2.0;
constexpr double kAcceptAbove = 0.1;
// A model decrease below this is none (rho: 1 when f did not increase either).
constexpr double kNoDecrease = 1e-12;
// s, rad: a tau or yaw this close to a side of the box is on it.
constexpr double kOnSide = 1e-9;
constexpr double kTimeEpsilon = 1e-9;  // s: a support foot that started later than this is a new one
constexpr double kTauEpsilon = 1e-15;  // s: a tau this close to the built one is the same
// The walk alone at table 8.9's boxes settles into a cycle of four steps,
// not two: the heading objective turns the feet with the CoM's sway and the
// left foot's yaw alternates between two values (docs/safe_sqp.md,
// "Counters"). The guess is the nearer in signature of the problems two and
// four steps back (nearest_cycle_entry), within kCycleMatchTolerance: its x
// then misses the rows by about as much, so the solver certifies the guess
// from it (WarmStart::certify); a guess that is not the answer costs a
// repair of the objective level (hundreds of changes), more than the
// shifted guess.
// Active-set changes the solve from the periodic guess may take before the
// QP is solved again from the shifted guess: a right guess is certified
// with none, one off by a few rows repaired with some ten; a wrong one
// took 700-1200.
constexpr int kPeriodicGuessChanges = 50;

// m: a level-1 violation above this (up to sqp.tolerance) is an iterate of
// the relaxed QP (6.43), reported relaxed; below it the rows hold to the
// solver's round-off.
constexpr double kExactlyHeld = 1e-10;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return kMsPerSecond * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool solved(const solver::Result& r) { return r.info.status == solver::Status::Solved; }

// The rows and simple bounds whose state differs between `guess` (nullptr:
// a cold start, nothing held) and `answer`: those held at a bound in the
// answer (activations), and with `deactivations` those held in the guess.
std::uint32_t changed_rows(const solver::ActiveSet* guess, const solver::ActiveSet& answer, bool deactivations) {
  const auto held = [](solver::Bound b) { return b == solver::Bound::Lower || b == solver::Bound::Upper; };
  const auto count = [&](const std::vector<std::vector<solver::Bound>>* g,
                         const std::vector<std::vector<solver::Bound>>& a) {
    std::uint32_t n = 0;
    for (std::size_t l = 0; l < a.size(); ++l)
      for (std::size_t k = 0; k < a[l].size(); ++k) {
        const solver::Bound before = g && l < g->size() && k < (*g)[l].size() ? (*g)[l][k] : solver::Bound::Inactive;
        const solver::Bound after = a[l][k];
        if (before == after) continue;
        n += held(after);
        n += deactivations && held(before);
      }
    return n;
  };
  return count(guess ? &guess->rows : nullptr, answer.rows) + count(guess ? &guess->bounds : nullptr, answer.bounds);
}

}  // namespace

std::uint32_t activations_needed(const solver::ActiveSet* guess, const solver::ActiveSet& answer) {
  return changed_rows(guess, answer, false);
}

std::uint32_t active_set_distance(const solver::ActiveSet* guess, const solver::ActiveSet& answer) {
  return changed_rows(guess, answer, true);
}

bool nonlinear_mpc(const PlannerConfig& config) {
  return config.sqp.always || config.mpc.step_duration_interval > 0.0 || config.mpc.step_rotation_interval > 0.0;
}

SqpSolver::SqpSolver(const PlannerConfig& config, Hierarchy hierarchy, int person_slots)
    : config_(config),
      hierarchy_(hierarchy),
      person_slots_(person_slots),
      problem_(config, hierarchy, person_slots),
      solver_(config.solver) {
  fixed_tau_ = config.mpc.tau;
  fixed_ = std::make_unique<ProblemBuilder>(config_, hierarchy_, person_slots_);
  plan_config_ = config_;
  const int J = problem_.footstep_variables();
  z_ = Eigen::VectorXd::Zero(problem_.num_variables());
  z_k_ = z_new_ = memory_z_ = z_;
  box_.theta.assign(static_cast<std::size_t>(J), Interval{});
  centre_theta_.assign(static_cast<std::size_t>(J), 0.0);
  memory_theta_ = centre_theta_;
  two_steps_.resize(static_cast<std::size_t>(kFourStepCycle * config.mpc.samples_per_step));
}

// The centre of the first box: the tau the robot follows, and the yaws of
// the last accepted answer (shifted by one foot when a step ended since),
// the support foot's yaw for the feet it did not have.
void SqpSolver::centre(const PeriodData& data, const SolveClock& now, double centre_tau) {
  const auto& m = config_.mpc;
  centre_tau_ = std::clamp(centre_tau, m.tau_min, m.tau_max);
  const int J = problem_.footstep_variables();
  const int shift = has_memory_ && now.step_start > memory_step_start_ + kTimeEpsilon ? 1 : 0;
  double last = data.support.theta;
  for (int j = 1; j <= J; ++j) {
    if (m.step_rotation_interval > 0.0 && has_memory_ && j + shift <= J)
      last = memory_theta_[static_cast<std::size_t>(j + shift - 1)];
    centre_theta_[static_cast<std::size_t>(j - 1)] = last;
  }
}

// The box of `scale` times the configured widths around the iterate z_k_,
// tau within [tau_min, tau_max]; a point while the rest rows apply (they
// cannot hold over an interval of tau) and for the feet the horizon does
// not reach.
void SqpSolver::box_at(const PeriodData& data, double scale, SqpBox& box) const {
  const auto& m = config_.mpc;
  const double tau = z_k_(problem_.tau_var());
  const bool rest = (m.terminal_rest && hierarchy_ != Hierarchy::Plain) || data.stopping;
  const double half_tau = rest ? 0.0 : 0.5 * scale * m.step_duration_interval / m.samples_per_step;
  box.tau = {std::max(m.tau_min, tau - half_tau), std::min(m.tau_max, tau + half_tau)};
  const double half_theta = 0.5 * scale * m.step_rotation_interval * kDegrees;
  const int reached = problem_.layout().future_feet();
  for (int j = 1; j <= problem_.footstep_variables(); ++j) {
    const double t = z_k_(problem_.theta_var(j));
    const double h = j <= reached ? half_theta : 0.0;
    box.theta[static_cast<std::size_t>(j - 1)] = {t - h, t + h};
  }
}

// The first iterate: the last answer's accelerations one sample on (the
// linearization point of the objective), tau and yaws at the centre.
void SqpSolver::shifted_guess(const PeriodData& data) {
  (void)data;
  const int N = problem_.horizon();
  z_k_.setZero();
  if (has_memory_)
    for (int axis = 0; axis < 2; ++axis)
      for (int i = 1; i <= N; ++i)
        z_k_(problem_.acc_var(i, axis)) = memory_z_(problem_.acc_var(std::min(i + 1, N), axis));
  z_k_(problem_.tau_var()) = centre_tau_;
  for (int j = 1; j <= problem_.footstep_variables(); ++j)
    z_k_(problem_.theta_var(j)) = centre_theta_[static_cast<std::size_t>(j - 1)];
}

const ProblemBuilder& SqpSolver::builder_for(double tau, const PeriodData& data) {
  if (std::abs(tau - fixed_tau_) > kTauEpsilon) {
    fixed_->set_tau(tau);  // in place: no allocation
    fixed_tau_ = tau;
  }
  fixed_data_ = data;
  fixed_data_.step_elapsed = problem_.layout().elapsed * tau;
  fixed_->build(fixed_data_);
  return *fixed_;
}

void SqpSolver::answer_to_fixed(const PeriodData& data) {
  builder_for(tau(), data);
  problem_.fixed_timing(z_, x_fixed_);
  x_fixed_.head(2 * problem_.horizon()) /= config_.mpc.jerk_unit;
  result_.x = x_fixed_;
}

const solver::Result& SqpSolver::solve_qp(const solver::Problem& qp, int k, const PeriodData& data,
                                          bool point_only) {
  const auto tq = std::chrono::steady_clock::now();
  // The first QP from the problem two (or four) steps back when it is the
  // same problem up to a rotation and a translation (two_steps, (8.2)-(8.3)):
  // its x is the answer of a nearly equal problem, which misses the rows the
  // guess holds by about the state's difference, so the solver certifies
  // the guess from it (WarmStart::certify) rather than identifying the set
  // again. A guess that is not the answer would cost a repair of the
  // objective level (hundreds of changes): that solve stops at
  // kPeriodicGuessChanges and the QP is solved again from the shifted guess.
  const bool two_steps = k == 1 && config_.sqp.warm_start == SqpWarmStart::TwoSteps && two_steps_guess(data);
  const solver::Result* r = nullptr;
  int iterations = result_.info.iterations, changes = result_.info.active_set_changes;
  const auto add_work = [&](const solver::Result& q) {
    iterations += q.info.iterations;
    changes += q.info.active_set_changes;
    stats_.factorizations += static_cast<std::uint32_t>(q.info.active_set_changes);
  };
  if (two_steps) {
    const solver::Settings& st = solver_.settings();
    const int max_iterations = st.max_iterations, max_changes = st.max_active_set_changes;
    solver_.set_work_limits(max_iterations, std::min(max_changes, kPeriodicGuessChanges));
    r = &solver_.solve(qp, solver::WarmStart{&periodic_set_, &periodic_x_, true});
    solver_.set_work_limits(max_iterations, max_changes);
    add_work(*r);
    first_guess_valid_ = true;
    first_guess_ = periodic_set_;
    if (!solved(*r)) r = nullptr;
  }
  if (r == nullptr) {
    // Iteration k > 1 starts from iteration k-1's answer; the first from the
    // last period's QP shifted by the samples elapsed (shift_guess).
    const bool warm = k > 1 || has_guess_;
    solver::WarmStart ws{warm ? &guess_set_ : nullptr, warm ? &guess_x_ : nullptr};
    // point_only (Algorithm 3 with nobody in view: two levels): the solver's
    // identification phase names the set from the shifted point alone better
    // than from the shifted set too (docs/safe_sqp.md, "Cost").
    if (k == 1 && point_only) ws.active_set = nullptr;
    if (k == 1) {
      // The lower bound counts from the working set the solver starts
      // from (docs/safe_sqp.md, "Counters").
      first_guess_valid_ = warm;
      if (ws.active_set)
        SqpProblem::start_set(qp, guess_x_, &guess_set_, solver_.settings().feasibility_tolerance, first_guess_);
      else if (warm) SqpProblem::violated_set(qp, guess_x_, first_guess_);
    }
    r = &solver_.solve(qp, ws);
    add_work(*r);
  }
  if (solved(*r)) {
    guess_fresh_ = true;
    guess_set_ = r->active_set;
    guess_x_ = r->x;
    has_guess_ = true;
  }
  stats_.qp_ms += ms_since(tq);
  stats_.newton_iterations = static_cast<std::uint32_t>(k);
  stats_.factorization_lower_bound = active_set_distance(first_guess_valid_ ? &first_guess_ : nullptr, r->active_set);
  result_.info = r->info;
  result_.info.iterations = iterations;
  result_.info.active_set_changes = changes;
  result_.squared_norm = r->squared_norm;
  return *r;
}

bool SqpSolver::on_box_side(const Eigen::VectorXd& z) const {
  const auto& m = config_.mpc;
  const auto at = [](double v, double side) { return std::abs(v - side) <= kOnSide; };
  const double tau = z(problem_.tau_var());
  if (!box_.tau.collapsed() && ((at(tau, box_.tau.lo) && box_.tau.lo > m.tau_min + kOnSide) ||
                                (at(tau, box_.tau.hi) && box_.tau.hi < m.tau_max - kOnSide)))
    return true;
  for (int j = 1; j <= problem_.footstep_variables(); ++j) {
    const Interval& t = box_.theta[static_cast<std::size_t>(j - 1)];
    const double v = z(problem_.theta_var(j));
    if (!t.collapsed() && (at(v, t.lo) || at(v, t.hi))) return true;
  }
  return false;
}

const solver::Result& SqpSolver::solve(PeriodData& data, int active_horizon, const SolveClock& now,
                                       double centre_tau) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& m = config_.mpc;
  const double eps = config_.sqp.tolerance;
  data.active_horizon = active_horizon;
  period_ = data;
  const bool zero_width = !(m.step_duration_interval > 0.0 || m.step_rotation_interval > 0.0);
  centre(data, now, zero_width ? m.tau : centre_tau);
  // The schedule first (the box needs the feet the horizon reaches).
  problem_.schedule(data, m.tau);
  shifted_guess(data);
  stats_ = SqpStats{};
  stats_.method = zero_width ? "fixed" : (config_.sqp.method == SqpMethod::Safe ? "safe" : "line_search");
  result_.info = solver::Info{};
  feasible_ = false;
  if (!zero_width && config_.sqp.method == SqpMethod::LineSearch) {
    solve_line_search(data);
    answer_to_fixed(data);
    stats_.total_ms = ms_since(t0);
    return result_;
  }
  double scale = 1.0;
  const int K = zero_width ? 1 : config_.sqp.max_iterations;
  const bool first_feasible = config_.sqp.stop_at_first_feasible || zero_width;
  // The period's work budget (sqp.period_changes, sqp.period_time_limit)
  // and the rejected iterates that make no progress: either sends the
  // period to the last resort at once.
  double last_hard = std::numeric_limits<double>::infinity();
  bool to_last_resort = false, budget_ended = false;
  const auto over_budget = [&] {
    const auto& q = config_.sqp;
    return (q.period_changes > 0 && result_.info.active_set_changes >= q.period_changes) ||
           (q.period_time_limit > 0.0 && ms_since(t0) >= kMsPerSecond * q.period_time_limit);
  };
  for (int k = 1; k <= K; ++k) {
    // The last resort (k == K) only while no feasible answer is accepted.
    const bool last_resort = !feasible_ && (k == K || to_last_resort);
    const bool point = zero_width || scale < kCollapseFraction || last_resort;
    if (point && !zero_width) {
      // The last resort: the fixed-timing problem of the followed tau, every
      // foot at the support foot's yaw (so Safe SQP is never less feasible
      // than fixed timing), linearized there.
      z_k_(problem_.tau_var()) = centre_tau_;
      for (int j = 1; j <= problem_.footstep_variables(); ++j) z_k_(problem_.theta_var(j)) = data.support.theta;
    }
    box_at(data, point ? 0.0 : scale, box_);
    problem_.build(data, m.tau, box_, z_k_);
    if (k == 1) shift_guess(now);  // the shifted guess (the periodic one goes first when it applies)
    const solver::Result& r = solve_qp(problem_.problem(), k, data, !data.anyone_in_view());
    if (!solved(r)) {
      stats_.termination = "solver";
      break;
    }
    SqpIterate it;
    it.iteration = k;
    it.box_scale = point ? 0.0 : scale;
    z_new_ = r.x;
    const double step = (z_new_ - z_k_).norm();
    // Level 1 holds: the iterate meets the nonlinear constraints on the
    // whole box (6.33)-(6.35). Relaxed (6.43): accepted only when its
    // nonlinear violation (6.44) is within eps at its own tau and yaws.
    const double hard = problem_.level_violation(z_new_, 0);
    const bool holds = hard <= eps;
    const bool meets = holds || problem_.nonlinear_violation(z_new_) <= eps;
    if (first_feasible) {
      z_ = z_new_;
      if (meets) {
        feasible_ = true;
        stats_.relaxed = hard > kExactlyHeld;
        stats_.first_feasible_iteration = k;
        // section 8.3: the first feasible iterate
        stats_.termination = zero_width ? "fixed" : (budget_ended ? "budget" : "feasible");
        it.accepted = true;
        record(it);
        break;
      }
      // Rejected: x_k kept, the box halved around it. The last resort
      // follows at once when the halved box did not lower the level-1
      // violation (the box's centre, not its width, is infeasible: the
      // violation then grows towards that of the point, and 9 halvings
      // ended at the last resort anyway; docs/safe_sqp.md, "Rejected
      // iterations"), or when the period's budget is spent.
      record(it);
      scale *= kBoxShrink;
      if (last_resort) {
        stats_.termination = budget_ended ? "budget" : (k < K ? "no_progress" : "max_iterations");
        break;
      }
      if (!(hard < last_hard)) to_last_resort = true;
      last_hard = hard;
      if (over_budget()) to_last_resort = budget_ended = true;
    } else {
      // Algorithm 3 in full (lines 7-31).
      bool accept = meets;
      if (!holds) {
        scale *= kBoxShrink;  // lines 7-14: the linear constraints were inconsistent
      } else {
        // (6.42): the actual against the Gauss-Newton model's decrease.
        const double f_k = objective_value(problem_.problem().levels.back(), z_k_);
        const double m_new = objective_value(problem_.problem().levels.back(), z_new_);
        it.box_bound_active = on_box_side(z_new_);
        const double f_new = objective_at(problem_, data, m.tau, box_, z_new_);
        const double predicted = f_k - m_new, actual = f_k - f_new;
        it.rho = predicted > kNoDecrease ? actual / predicted : (actual >= -kNoDecrease ? 1.0 : 0.0);
        it.rho_computed = true;
        if (it.rho < kShrinkBelow) scale *= kBoxShrink;
        else if (it.rho > kGrowAbove && it.box_bound_active) scale = std::min(1.0, scale * kBoxGrowth);
        accept = it.rho > kAcceptAbove;
      }
      if (accept) {
        z_ = z_new_;
        z_k_ = z_new_;
        if (!feasible_) stats_.first_feasible_iteration = k;
        feasible_ = true;
        stats_.relaxed = stats_.relaxed || hard > kExactlyHeld;
      } else if (!feasible_) {
        z_ = z_new_;  // no feasible answer yet: the last one, as with the first-feasible termination
      }
      it.accepted = accept;
      record(it);
    }
    if (step <= eps) {
      stats_.termination = "step";
      break;
    }
    stats_.termination = "max_iterations";
    if (!first_feasible && over_budget()) {
      // Anytime: the best feasible iterate so far (z_), or the last resort next.
      budget_ended = true;
      stats_.termination = "budget";
      if (feasible_) break;
      to_last_resort = true;
    }
  }
  if (zero_width && stats_.first_feasible_iteration < 0) stats_.relaxed = true;
  if (guess_fresh_) note_guess(now);  // else the guess keeps the time shift_guess gave it
  answer_to_fixed(data);
  stats_.total_ms = ms_since(t0);
  return result_;
}

// The guess is of `now`: its feet in the last build's problem (the same
// layout as the guess's QP), its time.
void SqpSolver::note_guess(const SolveClock& now) {
  guess_fresh_ = false;
  guess_feet_.resize(static_cast<std::size_t>(problem_.footstep_variables() + 1));
  for (int j = 1; j <= problem_.footstep_variables(); ++j)
    guess_feet_[static_cast<std::size_t>(j)] = problem_.foot(guess_x_, j);
  guess_stamp_ = now.stamp;
  guess_step_start_ = now.step_start;
}

void SqpSolver::shift_guess(const SolveClock& now) {
  if (!has_guess_ || guess_feet_.empty()) return;
  const double tau = guess_x_(problem_.tau_var());
  const int shift = static_cast<int>(std::lround((now.stamp - guess_stamp_) / tau));
  if (shift <= 0 || shift > problem_.horizon()) return;
  const int foot_shift = now.step_start > guess_step_start_ + kTimeEpsilon ? 1 : 0;
  problem_.shift_active_set(guess_set_, shift, shifted_set_);
  problem_.shift_point(guess_x_, shift, foot_shift, guess_feet_, shifted_x_);
  std::swap(guess_set_, shifted_set_);
  std::swap(guess_x_, shifted_x_);
  note_guess(now);  // a period whose QPs all fail keeps this guess, of now
}

void SqpSolver::write_plan(Plan& plan, const PeriodData& data, const RobotState& s, int horizon) const {
  (void)data;
  plan_config_.mpc.tau = tau();
  fixed_->physical(result_.x, plan_x_);
  planner::write_plan(plan, *fixed_, fixed_data_, plan_x_, s, horizon, plan_config_);
  plan.tau = tau();
  for (std::size_t j = 1; j < plan.footsteps.size(); ++j)
    plan.footsteps[j].theta = z_(problem_.theta_var(static_cast<int>(j)));
}

void SqpSolver::sign(const PeriodData& data, TwoStepsEntry& e) const {
  const double c = std::cos(data.support.theta), s = std::sin(data.support.theta);
  const auto local = [&](double x, double y) { return Vec2(c * x + s * y, -s * x + c * y); };
  const Vec2 p = local(data.x0x(0) - data.support.position.x(), data.x0y(0) - data.support.position.y());
  const Vec2 v = local(data.x0x(1), data.x0y(1)), a = local(data.x0x(2), data.x0y(2));
  e.state << p.x(), p.y(), v.x(), v.y(), a.x(), a.y();
  e.elapsed = problem_.layout().elapsed;
  const Vec2 r = data.velocity_ref.size() > 1 ? data.velocity_ref[1] : Vec2::Zero();
  e.velocity_ref = local(r.x(), r.y());
}

bool SqpSolver::two_steps_guess(const PeriodData& data) {
  if (data.anyone_in_view()) return false;
  for (const SampleHalfspace& h : data.obstacles)
    if (h.active) return false;
  TwoStepsEntry now;
  sign(data, now);
  // The nearest in signature of the problems two and four steps back (the
  // ring's entries 2 N_s and 4 N_s problems old).
  const TwoStepsEntry* best = nearest_cycle_entry(
      two_steps_, two_steps_next_, config_.mpc.samples_per_step, static_cast<int>(two_steps_.size()),
      [&](const TwoStepsEntry& e) {
        if (!e.valid || e.support.side != data.support.side || e.elapsed != now.elapsed) return -1.0;
        return std::max((now.state - e.state).cwiseAbs().maxCoeff(),
                        (now.velocity_ref - e.velocity_ref).cwiseAbs().maxCoeff());
      });
  if (best == nullptr) return false;
  const TwoStepsEntry& then = *best;
  periodic_set_ = then.active_set;
  periodic_x_ = then.z;
  const double turn = data.support.theta - then.support.theta;
  const double c = std::cos(turn), s = std::sin(turn);
  const int N = problem_.horizon(), J = problem_.footstep_variables();
  for (int i = 1; i <= N; ++i) {
    const double ax = then.z(problem_.acc_var(i, 0)), ay = then.z(problem_.acc_var(i, 1));
    periodic_x_(problem_.acc_var(i, 0)) = c * ax - s * ay;
    periodic_x_(problem_.acc_var(i, 1)) = s * ax + c * ay;
  }
  for (int j = 1; j <= J; ++j) {
    const Vec2 d(then.z(problem_.foot_var(j, 0)) - then.support.position.x(),
                 then.z(problem_.foot_var(j, 1)) - then.support.position.y());
    periodic_x_(problem_.foot_var(j, 0)) = data.support.position.x() + c * d.x() - s * d.y();
    periodic_x_(problem_.foot_var(j, 1)) = data.support.position.y() + s * d.x() + c * d.y();
    periodic_x_(problem_.theta_var(j)) += turn;
  }
  return true;
}

void SqpSolver::remember(const SolveClock& now) {
  TwoStepsEntry& e = two_steps_[static_cast<std::size_t>(two_steps_next_)];
  e.valid = has_guess_;
  e.active_set = guess_set_;
  e.z = z_;
  e.support = problem_.safe_input().support;
  sign(period_, e);
  two_steps_next_ = (two_steps_next_ + 1) % static_cast<int>(two_steps_.size());
  has_memory_ = true;
  memory_z_ = z_;
  for (int j = 1; j <= problem_.footstep_variables(); ++j)
    memory_theta_[static_cast<std::size_t>(j - 1)] = z_(problem_.theta_var(j));
  memory_step_start_ = now.step_start;
}

}  // namespace safewalk::planner
