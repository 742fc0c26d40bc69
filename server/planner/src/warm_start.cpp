#include "warm_start.hpp"

#include "periodic_guess.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::planner {
namespace {
constexpr int kPeriodSteps = 2;  // (8.2): the walk repeats every two physical steps (left, right)
// m, m/s, m/s^2: the state relative to the support foot, and the reference
// velocities, of two periods whose problems count as the same. A walk
// settling into its cycle is within it well before it repeats to round-off,
// and its guess of two steps before is already better than the shifted one.
constexpr double kPeriodicStateTolerance = 1e-3;
// PeriodicGuess::FourStepsCertified: the walk repeats every four steps
// when its feet's yaws alternate (the Safe SQP walk, docs/safe_sqp.md);
// the guess two or four steps back, matched to kCycleMatchTolerance in the
// state and the support heading, is certified, as Safe SQP's own periodic
// guess (periodic_guess.hpp).
// Two solves are of consecutive periods when the later one's stamp is
// after the earlier one's by at most this many times the longest sampling
// period (mpc.tau, or mpc.tau_max with variable timing).
constexpr double kConsecutiveGap = 1.5;
constexpr double kTimeEpsilon = 1e-9;   // s: phases this close are the same
constexpr double kAngleEpsilon = 1e-9;  // rad: headings this close are the same
// The damping lambda of the first level solved alone (solve_first_level_from):
// its n rows lambda x = 0 make the one-level problem two levels, which the
// identification phase solves in its weighted form. The first level's
// minimum does not depend on it (the damping comes after it); 1e-3 to 1e-1
// take the same work.
constexpr double kFirstLevelDamping = 1e-2;
// The highest identification weight a scale gives (Settings: below 1).
constexpr double kMaxIdentificationWeight = 0.1;

solver::Settings scaled_identification(solver::Settings s, double scale) {
  s.identification_weight = std::min(s.identification_weight * scale, kMaxIdentificationWeight);
  return s;
}

solver::Settings damped(solver::Settings s) {
  s.regularization = std::max(s.regularization, kFirstLevelDamping);
  return s;
}
}  // namespace

HierarchySolver::HierarchySolver(const PlannerConfig& config, Hierarchy hierarchy, int person_slots,
                                 ShiftedGuess guess, double identification_scale, PeriodicGuess periodic)
    : builder_(std::make_unique<ProblemBuilder>(config, hierarchy, person_slots)),
      guess_(guess),
      periodic_(periodic),
      solver_(scaled_identification(config.solver, identification_scale)),
      tau_(config.mpc.tau),
      step_duration_(config.mpc.step_duration()),
      period_gap_(kConsecutiveGap * std::max(config.mpc.tau, config.mpc.tau_max)),
      first_solver_(damped(config.solver)) {
  slot_stride_ = std::max(builder_->person_slots(), builder_->footstep_variables()) + 1;
  period_samples_ = kPeriodSteps * config.mpc.samples_per_step;
  const auto& p = builder_->problem();
  warm_set_.rows.resize(p.levels.size());
  warm_set_.bounds.resize(p.levels.size());
  for (std::size_t l = 0; l < p.levels.size(); ++l) {
    warm_set_.rows[l].assign(p.levels[l].A.rows(), solver::Bound::Inactive);
    warm_set_.bounds[l].assign(p.levels[l].x_lb.size(), solver::Bound::Inactive);
  }
  warm_x_ = Eigen::VectorXd::Zero(builder_->num_variables());
  memory_x_ = warm_x_;
  spare_set_ = warm_set_;
  spare_x_ = warm_x_;
  ax_ = Eigen::VectorXd::Zero(p.levels[0].A.rows());
  memory_.assign(index(builder_->horizon(), kNumRowKinds - 1, slot_stride_ - 1) + 1, solver::Bound::Inactive);
  // Sized once: remembering a solve copies into them without allocating.
  current_.velocity_ref.assign(builder_->horizon() + 1, Vec2::Zero());
  first_problem_.num_variables = p.num_variables;
  first_problem_.levels.assign(1, p.levels[0]);
  first_set_.rows.assign(1, warm_set_.rows[0]);
  first_set_.bounds.assign(1, warm_set_.bounds[0]);
  history_.resize((periodic_ == PeriodicGuess::FourStepsCertified ? kFourStepCycle : kPeriodSteps) *
                  config.mpc.samples_per_step);
  for (Snapshot& s : history_) {
    s.signature.velocity_ref = current_.velocity_ref;
    s.rows = memory_;
    s.x = warm_x_;
  }
}

const solver::Result& HierarchySolver::solve(PeriodData& data, int active_horizon, const SolveClock& now) {
  return solve_from(*this, data, active_horizon, now);
}

const solver::Result& HierarchySolver::solve_from(const HierarchySolver& source, PeriodData& data, int active_horizon,
                                                  const SolveClock& now) {
  prepare_from(source, data, active_horizon, now);
  return solve_prepared();
}

const solver::Result& HierarchySolver::solve_first_level_from(const HierarchySolver& source, PeriodData& data,
                                                              int active_horizon, const SolveClock& now,
                                                              FirstLevelGuess guess) {
  prepare_from(source, data, active_horizon, now);
  first_problem_.levels[0] = builder_->problem().levels[0];  // same sizes: copied without allocating
  first_set_.rows[0] = warm_set_.rows[0];
  first_set_.bounds[0] = warm_set_.bounds[0];
  solver::WarmStart ws{guess == FirstLevelGuess::PointOnly ? nullptr : &first_set_, &warm_x_};
  return first_solver_.solve(first_problem_, ws);
}

const solver::Result& HierarchySolver::solve_prepared() {
  solver::WarmStart ws{&warm_set_, &warm_x_, certify_guess_ && warm_guess_ == WarmGuess::Periodic};
  const solver::Result& r = solver_.solve(builder_->problem(), ws);
  count_wrong_rows(r);
  return r;
}

void HierarchySolver::prepare_from(const HierarchySolver& source, PeriodData& data, int active_horizon,
                                   const SolveClock& now) {
  data.active_horizon = active_horizon;
  builder_->build(data);
  sign(data, now, current_);
  const HierarchySolver& from = source.has_memory_ && same_layout(source) ? source : *this;
  // The two-steps match first (the problem two steps back to 1e-3: the
  // solver certifies it when its x agrees); with FourStepsCertified, else
  // the nearer of two or four steps back to 1e-2, certified whatever its x.
  const Snapshot* then = periodic_match();
  certify_guess_ = false;
  if (periodic_ == PeriodicGuess::FourStepsCertified) {
    if (then == nullptr) then = cycle_match();
    certify_guess_ = then != nullptr;
  }
  if (then != nullptr) {
    prepare_periodic(*then);
  } else {
    prepare_warm_start(from, shift_from(from, now), foot_shift_from(from, now));
    // Two candidates, the source's and this solver's own memory: the one
    // whose x violates the first level less (in least squares) is kept.
    if (&from != this && has_memory_) {
      const double borrowed = first_level_residual(warm_x_);
      spare_set_ = warm_set_;
      spare_x_ = warm_x_;
      prepare_warm_start(*this, shift_from(*this, now), foot_shift_from(*this, now));
      if (warm_guess_ == WarmGuess::Cold || borrowed <= first_level_residual(warm_x_)) {
        std::swap(warm_set_, spare_set_);
        warm_x_.swap(spare_x_);
        warm_guess_ = WarmGuess::Borrowed;
      }
    }
  }
}

double HierarchySolver::first_level_residual(const Eigen::VectorXd& x) {
  const solver::Level& L = builder_->problem().levels[0];
  ax_.noalias() = L.A * x;
  double sum = 0.0;
  for (int k = 0; k < L.A.rows(); ++k) {
    const double v = ax_(k) < L.lb(k) ? L.lb(k) - ax_(k) : ax_(k) > L.ub(k) ? ax_(k) - L.ub(k) : 0.0;
    sum += v * v;
  }
  return sum;
}

void HierarchySolver::count_wrong_rows(const solver::Result& r) {
  wrong_rows_ = 0;
  const auto& levels = builder_->problem().levels;
  for (std::size_t l = 0; l < warm_set_.rows.size() && l < r.active_set.rows.size(); ++l)
    for (std::size_t k = 0; k < warm_set_.rows[l].size() && k < r.active_set.rows[l].size(); ++k)
      if (warm_set_.rows[l][k] != r.active_set.rows[l][k] &&
          !(std::isinf(levels[l].lb(k)) && std::isinf(levels[l].ub(k))))  // a free row costs nothing
        ++wrong_rows_;
}

bool HierarchySolver::same_layout(const HierarchySolver& source) const {
  return source.slot_stride_ == slot_stride_ && source.memory_.size() == memory_.size() &&
         source.builder_->horizon() == builder_->horizon() &&
         source.builder_->footstep_variables() == builder_->footstep_variables() &&
         source.memory_x_.size() == memory_x_.size();
}

int HierarchySolver::shift_from(const HierarchySolver& source, const SolveClock& now) const {
  return source.has_memory_ ? static_cast<int>(std::lround((now.stamp - source.memory_stamp_) / tau_)) : -1;
}

int HierarchySolver::foot_shift_from(const HierarchySolver& source, const SolveClock& now) const {
  if (!source.has_memory_) return 0;
  return std::max(0, static_cast<int>(std::lround((now.step_start - source.memory_step_start_) / step_duration_)));
}

void HierarchySolver::sign(const PeriodData& data, const SolveClock& now, Signature& s) const {
  s.stamp = now.stamp;
  const auto active = [](const SampleHalfspace& h) { return h.active; };
  s.periodic = !data.anyone_in_view() && std::none_of(data.obstacles.begin(), data.obstacles.end(), active);
  s.stopping = data.stopping;
  s.active_horizon = data.active_horizon;
  s.step_elapsed = data.step_elapsed;
  s.support = data.support;
  s.x0x = data.x0x;
  s.x0y = data.x0y;
  s.x0x(0) -= data.support.position.x();
  s.x0y(0) -= data.support.position.y();
  const int n = std::min(static_cast<int>(s.velocity_ref.size()), static_cast<int>(data.velocity_ref.size()));
  std::fill(s.velocity_ref.begin(), s.velocity_ref.end(), Vec2::Zero());
  std::copy_n(data.velocity_ref.begin(), n, s.velocity_ref.begin());
}

const HierarchySolver::Snapshot* HierarchySolver::periodic_match() const {
  const Signature& now = current_;
  if (!now.periodic) return nullptr;
  const double then_stamp = now.stamp - period_samples_ * tau_;
  for (const Snapshot& s : history_) {
    if (!s.valid || std::abs(s.signature.stamp - then_stamp) > 0.5 * tau_) continue;
    if (same_problem(s.signature, kPeriodicStateTolerance, kAngleEpsilon, nullptr)) return &s;
  }
  return nullptr;
}

const HierarchySolver::Snapshot* HierarchySolver::cycle_match() const {
  if (!current_.periodic) return nullptr;
  const int size = static_cast<int>(history_.size());
  const auto at_age = [&](int age) -> const Snapshot& {
    return history_[static_cast<std::size_t>((history_next_ + size - age) % size)];
  };
  // How far back the remembered solves are of consecutive periods, the
  // latest one's included (this solve's period follows it).
  int consecutive = 0;
  for (double later = current_.stamp; consecutive < size; ++consecutive) {
    const double gap = later - at_age(consecutive + 1).stamp;
    if (gap <= kTimeEpsilon || gap > period_gap_) break;
    later = at_age(consecutive + 1).stamp;
  }
  return nearest_cycle_entry(history_, history_next_, period_samples_ / kPeriodSteps, consecutive,
                             [&](const Snapshot& s) {
                               double d = 0.0;
                               if (!s.valid || !same_problem(s.signature, kCycleMatchTolerance,
                                                             kCycleMatchTolerance, &d))
                                 return -1.0;
                               return d;
                             });
}

bool HierarchySolver::same_problem(const Signature& then, double tolerance, double heading_tolerance,
                                   double* distance) const {
  const Signature& now = current_;
  if (then.stopping != now.stopping || then.active_horizon != now.active_horizon ||
      std::abs(then.step_elapsed - now.step_elapsed) > kTimeEpsilon || then.support.side != now.support.side)
    return false;
  double d = std::abs(then.support.theta - now.support.theta);
  if (d > heading_tolerance) return false;
  d = std::max({d, (then.x0x - now.x0x).lpNorm<Eigen::Infinity>(), (then.x0y - now.x0y).lpNorm<Eigen::Infinity>()});
  for (std::size_t i = 0; i < then.velocity_ref.size() && i < now.velocity_ref.size(); ++i)
    d = std::max(d, (then.velocity_ref[i] - now.velocity_ref[i]).lpNorm<Eigen::Infinity>());
  if (d > tolerance) return false;
  if (distance != nullptr) *distance = d;
  return true;
}

// (8.2) and (8.3): the rows as they were, the jerks as they were, the placed
// footsteps moved with the support foot (the pinned ones stay at 0).
void HierarchySolver::prepare_periodic(const Snapshot& then) {
  const ProblemBuilder& b = *builder_;
  const auto& tags = b.tags();
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (std::size_t r = 0; r < tags[l].size(); ++r) {
      const RowTag& t = tags[l][r];
      warm_set_.rows[l][r] = then.rows[index(t, t.sample, t.slot)];
    }
  warm_x_ = then.x;
  const Vec2 d = current_.support.position - then.signature.support.position;
  const double phase = current_.step_elapsed;
  const int used = std::min(b.footsteps_used(phase), b.foot_at(current_.active_horizon, phase));
  for (int j = 1; j <= used; ++j) {
    warm_x_(b.step_var(j, 0)) += d.x();
    warm_x_(b.step_var(j, 1)) += d.y();
  }
  warm_guess_ = WarmGuess::Periodic;
}

void HierarchySolver::prepare_warm_start(int shift, int foot_shift) { prepare_warm_start(*this, shift, foot_shift); }

void HierarchySolver::prepare_warm_start(const HierarchySolver& source, int shift, int foot_shift) {
  const ProblemBuilder& b = *builder_;
  const int N = b.horizon();
  if (!source.has_memory_ || shift < 0 || shift > N) {
    for (auto& lv : warm_set_.rows) std::fill(lv.begin(), lv.end(), solver::Bound::Inactive);
    warm_x_.setZero();
    warm_guess_ = WarmGuess::Cold;
    return;
  }
  const auto& tags = b.tags();
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (std::size_t r = 0; r < tags[l].size(); ++r)
      warm_set_.rows[l][r] = guess_for(source.memory_, tags[l][r], shift, foot_shift);
  // x: jerks shifted by `shift` samples, footsteps by the number of steps taken.
  Eigen::VectorXd& x = warm_x_;
  const Eigen::VectorXd& old = source.memory_x_;
  for (int axis = 0; axis < 2; ++axis)
    for (int i = 0; i < N; ++i) x(axis * N + i) = old(axis * N + std::min(i + shift, N - 1));
  // A remembered solve that ended at rest stays there with zero jerk: the
  // jerks entering the horizon keep it at rest instead of repeating the
  // last one (which leaves the rest state it reached).
  if (guess_ == ShiftedGuess::Completed && source.memory_rest_)
    for (int axis = 0; axis < 2; ++axis)
      for (int i = std::max(0, N - shift); i < N; ++i) x(axis * N + i) = 0.0;
  shift_footsteps(source, foot_shift);
  warm_guess_ = &source == this ? WarmGuess::Shifted : WarmGuess::Borrowed;
}

// Footstep j from the remembered footstep j + foot_shift. A footstep this
// problem pins (it does not start within the horizon) is at its pin, 0; one
// that starts within the horizon now and was pinned (or beyond the
// remembered ones) is placed as the gait repeats: a foot lands where the
// foot of the same side two steps before did, moved by what the other foot
// moved, s_j = s_(j-2) + s_(j-1) - s_(j-3) (s_0 the support foot, s_-1 the
// support foot of the remembered solve when one step was taken since).
void HierarchySolver::shift_footsteps(const HierarchySolver& source, int foot_shift) {
  const ProblemBuilder& b = *builder_;
  const int J = b.footstep_variables();
  const Eigen::VectorXd& old = source.memory_x_;
  const int used = std::min(b.footsteps_used(current_.step_elapsed),
                            b.foot_at(current_.active_horizon, current_.step_elapsed));
  const int placed = source.memory_used_ - foot_shift;  // remembered footsteps that were placed, renumbered
  const auto foot = [&](int j) -> Vec2 {  // footstep j of the guess (j >= 0), or the remembered support (-1)
    if (j == 0) return current_.support.position;
    if (j < 0) return source.memory_support_;
    return Vec2(warm_x_(b.step_var(j, 0)), warm_x_(b.step_var(j, 1)));
  };
  for (int j = 1; j <= J; ++j) {
    Vec2 s(old(b.step_var(std::min(j + foot_shift, J), 0)), old(b.step_var(std::min(j + foot_shift, J), 1)));
    if (guess_ == ShiftedGuess::AsRemembered) {
      // the remembered footsteps as they were
    } else if (j > used) {
      s.setZero();
    } else if (j > placed && j - 3 >= (foot_shift == 1 ? -1 : 0)) {
      s = foot(j - 2) + foot(j - 1) - foot(j - 3);
    }
    warm_x_(b.step_var(j, 0)) = s.x();
    warm_x_(b.step_var(j, 1)) = s.y();
  }
}

solver::Bound HierarchySolver::guess_for(const std::vector<solver::Bound>& memory, const RowTag& t, int shift,
                                         int foot_shift) const {
  if (t.sample == 0)  // a footstep pin: the remembered pin of the same footstep
    return memory[index(t, 0, std::min(t.slot + foot_shift, builder_->footstep_variables()))];
  return memory[index(t, std::min(t.sample + shift, builder_->horizon()), t.slot)];
}

void HierarchySolver::remember(const solver::Result& r, const SolveClock& now) {
  const auto& tags = builder_->tags();
  for (std::size_t l = 0; l < tags.size() && l < r.active_set.rows.size(); ++l)
    for (std::size_t k = 0; k < tags[l].size() && k < r.active_set.rows[l].size(); ++k) {
      const RowTag& t = tags[l][k];
      memory_[index(t, t.sample, t.slot)] = r.active_set.rows[l][k];
    }
  memory_x_ = r.x;
  memory_rest_ = false;  // a rest row is free unless the problem holds the rest state
  const auto& levels = builder_->problem().levels;
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (std::size_t k = 0; k < tags[l].size(); ++k)
      memory_rest_ |= tags[l][k].kind == RowKind::RestX && std::isfinite(levels[l].lb(static_cast<int>(k)));
  memory_used_ = std::min(builder_->footsteps_used(current_.step_elapsed),
                          builder_->foot_at(current_.active_horizon, current_.step_elapsed));
  memory_support_ = current_.support.position;
  has_memory_ = true;
  memory_stamp_ = now.stamp;
  memory_step_start_ = now.step_start;
  Snapshot& s = history_[history_next_];
  history_next_ = (history_next_ + 1) % static_cast<int>(history_.size());
  s.stamp = now.stamp;
  s.valid = current_.periodic;  // only a walk that can repeat is a periodic guess
  if (!s.valid) return;
  s.signature = current_;  // same sizes: copied without allocating
  s.rows = memory_;
  s.x = r.x;
}

}  // namespace safewalk::planner
