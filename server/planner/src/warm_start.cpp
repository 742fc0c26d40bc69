#include "warm_start.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::planner {

HierarchySolver::HierarchySolver(const PlannerConfig& config, Hierarchy hierarchy, int person_slots)
    : builder_(std::make_unique<ProblemBuilder>(config, hierarchy, person_slots)),
      solver_(config.solver),
      tau_(config.mpc.tau),
      step_duration_(config.mpc.step_duration()) {
  const auto& p = builder_->problem();
  warm_set_.rows.resize(p.levels.size());
  warm_set_.bounds.resize(p.levels.size());
  for (std::size_t l = 0; l < p.levels.size(); ++l) {
    warm_set_.rows[l].assign(p.levels[l].A.rows(), solver::Bound::Inactive);
    warm_set_.bounds[l].assign(p.levels[l].x_lb.size(), solver::Bound::Inactive);
  }
  warm_x_ = Eigen::VectorXd::Zero(builder_->num_variables());
  shift_buffer_ = warm_x_;
  memory_.assign(index(builder_->horizon() + 1, kNumRowKinds, 0) + 1, solver::Bound::Inactive);
}

const solver::Result& HierarchySolver::solve(PeriodData& data, int active_horizon, const SolveClock& now) {
  data.active_horizon = active_horizon;
  builder_->build(data);
  const int shift = has_memory_ ? static_cast<int>(std::lround((now.stamp - memory_stamp_) / tau_)) : -1;
  const int foot_shift =
      has_memory_ ? std::max(0, static_cast<int>(std::lround((now.step_start - memory_step_start_) / step_duration_)))
                  : 0;
  prepare_warm_start(shift, foot_shift);
  solver::WarmStart ws{&warm_set_, &warm_x_};
  return solver_.solve(builder_->problem(), ws);
}

void HierarchySolver::prepare_warm_start(int shift, int foot_shift) {
  const ProblemBuilder& b = *builder_;
  const int N = b.horizon();
  if (!has_memory_ || shift < 0 || shift > N) {
    for (auto& lv : warm_set_.rows) std::fill(lv.begin(), lv.end(), solver::Bound::Inactive);
    warm_x_.setZero();
    return;
  }
  const auto& tags = b.tags();
  for (std::size_t l = 0; l < tags.size(); ++l)
    for (std::size_t r = 0; r < tags[l].size(); ++r) {
      const RowTag& t = tags[l][r];
      const int from = t.sample + shift;
      warm_set_.rows[l][r] = (t.sample == 0 || from <= N) ? memory_[index(t, t.sample == 0 ? 0 : from)]
                                                          : solver::Bound::Inactive;
    }
  // x: jerks shifted by `shift` samples, footsteps by the number of steps taken.
  Eigen::VectorXd& x = warm_x_;
  Eigen::VectorXd& old = shift_buffer_;  // sized once: no allocation per period
  old = x;
  for (int axis = 0; axis < 2; ++axis)
    for (int i = 0; i < N; ++i) x(axis * N + i) = old(axis * N + std::min(i + shift, N - 1));
  const int J = b.footstep_variables();
  for (int axis = 0; axis < 2; ++axis)
    for (int j = 1; j <= J; ++j) x(b.step_var(j, axis)) = old(b.step_var(std::min(j + foot_shift, J), axis));
}

void HierarchySolver::remember(const solver::Result& r, const SolveClock& now) {
  const auto& tags = builder_->tags();
  for (std::size_t l = 0; l < tags.size() && l < r.active_set.rows.size(); ++l)
    for (std::size_t k = 0; k < tags[l].size() && k < r.active_set.rows[l].size(); ++k) {
      const RowTag& t = tags[l][k];
      memory_[index(t, t.sample)] = r.active_set.rows[l][k];
    }
  warm_x_ = r.x;
  has_memory_ = true;
  memory_stamp_ = now.stamp;
  memory_step_start_ = now.step_start;
}

}  // namespace safewalk::planner
