// The driver of LexLsSolver: a solve is prepare (the flattened rows), the
// start point, the warm start (certification of the guess, the probe of the
// first level, the identification phase), the cascade of levels, and the
// result. The public class owns its Impl; see lexls_impl.hpp for the layout
// of the implementation.
#include "lexls_impl.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace safewalk::solver {

bool LexLsSolver::Impl::out_of_budget() {
  if (result.info.iterations >= probe_limit) {
    probe_exhausted = true;
    return true;
  }
  if (result.info.iterations >= settings.max_iterations ||
      result.info.activations + result.info.deactivations >= settings.max_active_set_changes) {
    status = Status::MaxIterations;
    return true;
  }
  if (settings.time_limit > 0.0 && seconds_since(t_start) > settings.time_limit) {
    status = Status::TimeLimit;
    return true;
  }
  return false;
}

const Result& LexLsSolver::Impl::solve(const Problem& pb, const WarmStart& ws) {
  t_start = Clock::now();
  Info& info = result.info;
  info.status = Status::NotRun;
  info.iterations = info.activations = info.deactivations = info.active_set_changes = 0;
  info.certified_levels = info.level_iterations = 0;
  info.newton_factorizations = info.newton_factor_updates = info.newton_factor_losses = 0;
  info.setup_time_s = info.solve_time_s = 0.0;
  info.primal_residual = info.kkt_residual = 0.0;
  info.message.clear();
  status = Status::Solved;

  std::string msg = check_problem(pb);
  if (!msg.empty()) return invalid_input(pb, std::move(msg));
  prepare(pb);
  start_point(ws);
  const auto t_setup = Clock::now();
  info.setup_time_s = std::chrono::duration<double>(t_setup - t_start).count();

  bool identified = false;
  const int k0 = warm_start(ws, identified);
  levels_done = run_levels(k0, identified ? &id_guess : ws.active_set);
  write_result(pb);
  info.solve_time_s = seconds_since(t_setup);
  return result;
}

const Result& LexLsSolver::Impl::invalid_input(const Problem& pb, std::string msg) {
  Info& info = result.info;
  info.status = Status::InvalidInput;
  info.message = std::move(msg);
  result.x = Eigen::VectorXd::Zero(std::max(pb.num_variables, 0));
  result.violation.clear();
  result.bound_violation.clear();
  result.squared_norm.clear();
  result.active_set.rows.clear();
  result.active_set.bounds.clear();
  info.setup_time_s = seconds_since(t_start);
  return result;
}

// x = the warm start's x when it fits, else 0.
void LexLsSolver::Impl::start_point(const WarmStart& ws) {
  if (ws.x != nullptr && ws.x->size() == n && ws.x->allFinite())
    x.head(n) = *ws.x;
  else
    x.head(n).setZero();
}

// A guess whose x agrees with it on level 1 (guess_is_consistent: true of a
// problem's own answer, false of a crowd period's shifted guess), or one the
// caller marks (WarmStart::certify), is first certified (certify()): a right guess costs one batch factorization per
// level instead of the cascade's row-by-row updates, and a nearly right one
// is repaired from its first wrong level. Otherwise, in the problems of the
// identification phase, the phase (identify()) names the set; a warm start
// of a two-level problem first gets a short probe: the
// cascade's first level from the guess, a few iterations; when it finishes,
// the guess was good and the cascade goes on from there (the phase would only
// add its own iterations: a walk without people needs only a few changes from
// the shifted guess); when it does not, the problem restarts with the phase,
// whose set is certified in turn. A problem of more levels has no probe (its
// first level is only the feasibility rows, which the shifted guess's probe
// often finishes, and the cascade then walks the other levels alone), its
// phase's set is certified like any candidate, a failed certification of it is repaired and re-certified as the warm
// start's guess is (repair_cand), and one whose repair keeps no level (the
// candidate's points before its failing level violate free rows of the
// earlier levels) is dropped: the cascade starts from the warm start as
// without the phase. Returns the first level the cascade still
// has to solve; identified: the cascade starts from the phase's active set.
int LexLsSolver::Impl::warm_start(const WarmStart& ws, bool& identified) {
  ro_ready = false;
  repair_cand = nullptr;
  recertifications = 0;
  probe_limit = std::numeric_limits<int>::max();
  probe_exhausted = false;
  identified = false;
  const bool phase = identification_applies();
  if (ws.active_set != nullptr && (ws.certify || guess_is_consistent(*ws.active_set))) {
    const int k = certify(*ws.active_set);
    if (k < num_levels) repair_cand = ws.active_set;
    if (k > 0) return k;  // certified (num_levels), or repaired from level k
  }
  if (!(settings.identification_weight > 0.0 && phase)) return 0;
  const bool many = num_levels > 2;
  int k0 = 0;
  if (ws.active_set != nullptr && ws.x != nullptr && !many) k0 = probe_first_level(ws);
  if (k0 == 0 && status == Status::Solved) identified = identify(ws.active_set);
  if (identified && status == Status::Solved) {
    const ActiveSet* warm_cand = repair_cand;
    const int k = certify(id_guess);
    if (many && k < num_levels) repair_cand = &id_guess;
    if (k > 0) return k;
    if (many && ws.active_set != nullptr) {  // nothing kept: the cascade from the warm start, as without the phase
      restart(false);
      start_point(ws);
      identified = false;
      repair_cand = warm_cand;
      return 0;
    }
  }
  return k0;
}

// The probe: level 0 from the warm start, at most kProbeIterations. Returns 1
// when it finished the level; else 0, and a probe that ran out restarts the
// problem (the counters of info are kept, and the probe's QR of S serves again).
int LexLsSolver::Impl::probe_first_level(const WarmStart& ws) {
  probe_limit = result.info.iterations + detail::kProbeIterations;
  const bool done = !start_level(0, ws.active_set) || run_level(0);
  probe_limit = std::numeric_limits<int>::max();
  if (done) {
    finish_level(0);
    return 1;
  }
  if (probe_exhausted) {
    restart(true);
    start_point(ws);
  }
  return 0;
}

// The cascade from level k0 (each level from the guess); returns the number
// of levels whose optimum is reached (num_levels when it ran to the end).
int LexLsSolver::Impl::run_levels(int k0, const ActiveSet* guess) {
  int k = k0;
  for (; k < num_levels && status == Status::Solved; ++k) {
    if (start_level(k, guess) && !run_level(k)) break;
    finish_level(k);
    if (repair_cand != nullptr && k + 1 < num_levels && recertifications < detail::kMaxRecertifications) {
      const int kept = recertify(k + 1);
      if (kept > k + 1) k = kept - 1;  // (the loop's ++k: the cascade goes on from kept)
    }
  }
  return k;
}

void LexLsSolver::Impl::write_result(const Problem& pb) {
  result.x = x.head(n);
  evaluate(pb, result.x, result);
  write_active_set();
  result.info.status = status;
  result.info.active_set_changes = result.info.activations + result.info.deactivations;
  if (settings.compute_residuals) compute_residuals();
}

// ---- the public class ----

namespace {

[[noreturn]] void throw_moved_from(const char* what) {
  throw std::logic_error(std::string("safewalk::solver::LexLsSolver::") + what +
                         ": the solver was moved from (assign a solver to it first)");
}

}  // namespace

LexLsSolver::LexLsSolver(const Settings& settings) {
  const std::string e = settings.validate();
  if (!e.empty()) throw std::invalid_argument("safewalk::solver::Settings: " + e);
  impl_ = std::make_unique<Impl>();
  impl_->settings = settings;
}

LexLsSolver::~LexLsSolver() = default;
LexLsSolver::LexLsSolver(LexLsSolver&& other) noexcept = default;
LexLsSolver& LexLsSolver::operator=(LexLsSolver&& other) noexcept = default;

void LexLsSolver::reserve(int num_variables, const std::vector<int>& rows_per_level) {
  if (!impl_) throw_moved_from("reserve");
  int total = 0, max_level = 0;
  for (int r : rows_per_level) {
    total += r;
    max_level = std::max(max_level, r);
  }
  int levels = static_cast<int>(rows_per_level.size());
  if (impl_->settings.regularization > 0.0) {
    total += num_variables;
    max_level = std::max(max_level, num_variables);
    ++levels;
  }
  impl_->ensure_capacity(num_variables, total, max_level, levels);
}

const Result& LexLsSolver::solve(const Problem& problem, const WarmStart& warm_start) {
  if (!impl_) throw_moved_from("solve");
  return impl_->solve(problem, warm_start);
}

void LexLsSolver::set_work_limits(int max_iterations, int max_active_set_changes) {
  if (!impl_) throw_moved_from("set_work_limits");
  Settings s = impl_->settings;
  s.max_iterations = max_iterations;
  s.max_active_set_changes = max_active_set_changes;
  const std::string e = s.validate();
  if (!e.empty()) throw std::invalid_argument("safewalk::solver::LexLsSolver::set_work_limits: " + e);
  impl_->settings = s;
}

const Settings& LexLsSolver::settings() const {
  static const Settings defaults{};
  return impl_ ? impl_->settings : defaults;
}

const Result& LexLsSolver::result() const {
  static const Result empty{};
  return impl_ ? impl_->result : empty;
}

}  // namespace safewalk::solver
