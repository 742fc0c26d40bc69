// Bad input gets InvalidInput with a message naming what is wrong and where;
// limits return the best iterate, flagged; settings are validated once.
#include "safewalk/solver/lexls.hpp"
#include "support/random_problems.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sw = safewalk::solver;

namespace {

sw::Problem small_problem() {
  sw::Problem pb;
  pb.num_variables = 3;
  sw::Level L;
  L.A = Eigen::MatrixXd::Identity(2, 3);
  L.lb = Eigen::Vector2d(0.0, -1.0);
  L.ub = Eigen::Vector2d(1.0, 1.0);
  pb.levels.push_back(L);
  pb.levels.push_back(L);
  return pb;
}

void expect_invalid(const sw::Problem& pb, const std::string& message) {
  EXPECT_EQ(sw::check_problem(pb), message);
  sw::LexLsSolver fast;
  const sw::Result& r = fast.solve(pb);
  EXPECT_EQ(r.info.status, sw::Status::InvalidInput);
  EXPECT_EQ(r.info.message, message);
  EXPECT_EQ(r.x.size(), std::max(pb.num_variables, 0));
  if (r.x.size() > 0) {
    EXPECT_EQ(r.x.norm(), 0.0);
  }
  sw::CascadeSolver reference;
  EXPECT_EQ(reference.solve(pb).info.status, sw::Status::InvalidInput);
  EXPECT_EQ(reference.result().info.message, message);
}

}  // namespace

TEST(solver_input, ValidProblemHasNoMessage) { EXPECT_EQ(sw::check_problem(small_problem()), ""); }

TEST(solver_input, NegativeVariables) {
  sw::Problem pb = small_problem();
  pb.num_variables = -2;
  expect_invalid(pb, "num_variables (-2) < 0");
}

TEST(solver_input, WrongColumns) {
  sw::Problem pb = small_problem();
  pb.levels[1].A = Eigen::MatrixXd::Identity(2, 4);
  expect_invalid(pb, "level 1: A has 4 columns, expected num_variables = 3");
}

TEST(solver_input, WrongBoundSizes) {
  sw::Problem pb = small_problem();
  pb.levels[0].lb = Eigen::Vector3d::Zero();
  expect_invalid(pb, "level 0: lb has 3 entries, expected 2 (the rows of A)");
  pb = small_problem();
  pb.levels[1].ub.resize(0);
  expect_invalid(pb, "level 1: ub has 0 entries, expected 2 (the rows of A)");
  pb = small_problem();
  pb.levels[1].x_lb = Eigen::Vector3d::Zero();
  expect_invalid(pb, "level 1: x_lb has 3 entries and x_ub 0, expected both 0 or both num_variables = 3");
}

TEST(solver_input, NonFiniteMatrix) {
  sw::Problem pb = small_problem();
  pb.levels[1].A(1, 2) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(pb, "level 1 row 1 column 2: A is NaN");
  pb = small_problem();
  pb.levels[0].A(0, 1) = -sw::kInfinity;
  expect_invalid(pb, "level 0 row 0 column 1: A is inf");
}

// A level large enough for the finite test's vectorized sum (odd sizes:
// its packets and the remainder): one non-finite entry anywhere is found
// and named, and entries of any finite size, whose squares and sums would
// overflow, are accepted.
TEST(solver_input, NonFiniteEntryOfALargeMatrix) {
  constexpr int kRows = 37, kCols = 41;
  sw::Problem pb;
  pb.num_variables = kCols;
  sw::Level level;
  level.A = Eigen::MatrixXd::Constant(kRows, kCols, 1e308);
  for (int c = 0; c < kCols; c += 2) level.A.col(c) *= -1.0;
  level.lb = Eigen::VectorXd::Constant(kRows, -1.0);
  level.ub = Eigen::VectorXd::Constant(kRows, 1.0);
  pb.levels.push_back(level);
  EXPECT_EQ(sw::check_problem(pb), "");
  const int cells[][2] = {{0, 0}, {kRows - 1, kCols - 1}, {18, 20}, {kRows - 1, 0}, {0, kCols - 1}};
  for (const auto& cell : cells) {
    for (const double bad : {sw::kInfinity, -sw::kInfinity, std::numeric_limits<double>::quiet_NaN()}) {
      sw::Problem p = pb;
      p.levels[0].A(cell[0], cell[1]) = bad;
      const std::string what = std::isnan(bad) ? "NaN" : "inf";
      EXPECT_EQ(sw::check_problem(p), "level 0 row " + std::to_string(cell[0]) + " column " +
                                          std::to_string(cell[1]) + ": A is " + what);
    }
  }
}

TEST(solver_input, BadBounds) {
  sw::Problem pb = small_problem();
  pb.levels[1].lb[1] = 3.0;
  expect_invalid(pb, "level 1 row 1: lb (3) > ub (1)");
  pb = small_problem();
  pb.levels[0].ub[0] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(pb, "level 0 row 0: ub is NaN");
  pb = small_problem();
  pb.levels[0].lb[1] = sw::kInfinity;
  expect_invalid(pb, "level 0 row 1: lb is +inf");
  pb = small_problem();
  pb.levels[0].ub[1] = -sw::kInfinity;
  expect_invalid(pb, "level 0 row 1: ub is -inf");
  pb = small_problem();
  pb.levels[1].x_lb = Eigen::Vector3d(0.0, 2.0, 0.0);
  pb.levels[1].x_ub = Eigen::Vector3d(1.0, 1.0, 1.0);
  expect_invalid(pb, "level 1 bound 1: x_lb (2) > x_ub (1)");
}

TEST(solver_input, SettingsAreValidated) {
  sw::Settings s;
  EXPECT_EQ(s.validate(), "");
  s.regularization = -1.0;
  EXPECT_EQ(s.validate(), "regularization (-1) must be finite and >= 0");
  EXPECT_THROW(sw::LexLsSolver{s}, std::invalid_argument);
  EXPECT_THROW(sw::CascadeSolver{s}, std::invalid_argument);
  s = {};
  s.max_iterations = 0;
  EXPECT_EQ(s.validate(), "max_iterations (0) must be >= 1");
  s = {};
  s.feasibility_tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(s.validate(), "");
  s = {};
  s.identification_weight = 1.0;
  EXPECT_EQ(s.validate(), "identification_weight (1) must be in [0, 1) (0 = off)");
  s.identification_weight = -1e-3;
  EXPECT_EQ(s.validate(), "identification_weight (-0.001) must be in [0, 1) (0 = off)");
  s.identification_weight = 0.0;
  EXPECT_EQ(s.validate(), "");
  s = {};
  s.identification_levels = 1;
  EXPECT_EQ(s.validate(), "identification_levels (1) must be >= 2");
  EXPECT_THROW(sw::LexLsSolver{s}, std::invalid_argument);
  s.identification_levels = 30;
  EXPECT_EQ(s.validate(), "");
}

TEST(solver_input, NotRunBeforeSolve) {
  sw::LexLsSolver s;
  EXPECT_EQ(s.result().info.status, sw::Status::NotRun);
  EXPECT_STREQ(sw::to_string(sw::Status::NotRun), "not_run");
  EXPECT_STREQ(sw::to_string(sw::Status::InvalidInput), "invalid_input");
}

TEST(solver_input, IterationLimitReturnsBestIterateFlagged) {
  sw::testing::RandomProblemOptions opt;
  opt.min_variables = 20;
  opt.max_variables = 30;
  int limited = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const sw::Problem pb = sw::testing::random_problem(seed, opt);
    sw::LexLsSolver full;
    const sw::Result& done = full.solve(pb);
    if (done.info.iterations < 3) continue;
    sw::Settings s;
    s.max_iterations = done.info.iterations / 2;
    sw::LexLsSolver limited_solver(s);
    const sw::Result& r = limited_solver.solve(pb);
    EXPECT_EQ(r.info.status, sw::Status::MaxIterations);
    ASSERT_EQ(r.x.size(), pb.num_variables);
    EXPECT_TRUE(r.x.allFinite());
    // The reported violations are those of the returned x.
    sw::Result check;
    sw::evaluate(pb, r.x, check);
    for (std::size_t k = 0; k < pb.levels.size(); ++k) EXPECT_EQ(check.squared_norm[k], r.squared_norm[k]);
    // The same limit set on a solver between its solves (set_work_limits):
    // it stops where this one did, and solves again once it is lifted.
    sw::LexLsSolver reused;
    reused.set_work_limits(s.max_iterations, s.max_active_set_changes);
    const sw::Result& again = reused.solve(pb);
    EXPECT_EQ(again.info.status, sw::Status::MaxIterations);
    EXPECT_EQ(again.info.iterations, r.info.iterations);
    EXPECT_EQ(again.x, r.x);
    reused.set_work_limits(sw::Settings{}.max_iterations, sw::Settings{}.max_active_set_changes);
    EXPECT_EQ(reused.solve(pb).info.status, sw::Status::Solved);
    EXPECT_EQ(reused.result().x, done.x);
    ++limited;
  }
  EXPECT_GT(limited, 5);
}

// set_work_limits on a solver that was built with other limits refuses
// invalid ones (and keeps its own).
TEST(solver_input, WorkLimitsAreValidated) {
  sw::LexLsSolver solver;
  EXPECT_THROW(solver.set_work_limits(0, 10), std::invalid_argument);
  EXPECT_THROW(solver.set_work_limits(10, -1), std::invalid_argument);
  EXPECT_EQ(solver.settings().max_iterations, sw::Settings{}.max_iterations);
}

TEST(solver_input, TimeLimitIsFlagged) {
  sw::testing::RandomProblemOptions opt;
  opt.min_variables = 60;
  opt.max_variables = 80;
  sw::Settings s;
  s.time_limit = 1e-9;
  sw::LexLsSolver solver(s);
  const sw::Problem pb = sw::testing::random_problem(3, opt);
  const sw::Result& r = solver.solve(pb);
  EXPECT_EQ(r.info.status, sw::Status::TimeLimit);
  EXPECT_TRUE(r.x.allFinite());
}

namespace {

// The logic_error message of f(), empty when it does not throw one.
template <class F>
std::string logic_error_of(F&& f) {
  try {
    f();
  } catch (const std::logic_error& e) {
    return e.what();
  }
  return {};
}

}  // namespace

// A moved-from solver: solve() and reserve() throw std::logic_error naming
// themselves, settings() are the defaults, result() is empty and NotRun; a
// solver move-assigned to it solves again, bit for bit as before the moves.
TEST(solver_input, MovedFromSolverHasADocumentedContract) {
  sw::Settings settings;
  settings.max_iterations = 1234;
  const sw::Problem pb = sw::testing::random_problem(17);
  sw::LexLsSolver a(settings);
  const Eigen::VectorXd x_ref = a.solve(pb).x;
  ASSERT_EQ(a.result().info.status, sw::Status::Solved);

  sw::LexLsSolver b(std::move(a));
  EXPECT_EQ(b.settings().max_iterations, 1234);
  EXPECT_TRUE(b.result().x == x_ref);
  const std::string solve_error = logic_error_of([&] { a.solve(pb); });
  EXPECT_NE(solve_error.find("LexLsSolver::solve"), std::string::npos) << solve_error;
  EXPECT_NE(solve_error.find("moved from"), std::string::npos) << solve_error;
  const std::string reserve_error = logic_error_of([&] { a.reserve(3, {2, 2}); });
  EXPECT_NE(reserve_error.find("LexLsSolver::reserve"), std::string::npos) << reserve_error;
  const std::string limits_error = logic_error_of([&] { a.set_work_limits(5, 5); });
  EXPECT_NE(limits_error.find("LexLsSolver::set_work_limits"), std::string::npos) << limits_error;
  EXPECT_EQ(a.settings().max_iterations, sw::Settings{}.max_iterations);
  EXPECT_EQ(a.result().info.status, sw::Status::NotRun);
  EXPECT_EQ(a.result().x.size(), 0);
  EXPECT_TRUE(a.result().active_set.rows.empty());

  a = std::move(b);  // back
  EXPECT_FALSE(logic_error_of([&] { b.solve(pb); }).empty());
  EXPECT_EQ(a.settings().max_iterations, 1234);
  const sw::Result& r = a.solve(pb);
  ASSERT_EQ(r.info.status, sw::Status::Solved);
  ASSERT_EQ(r.x.size(), x_ref.size());
  EXPECT_TRUE(r.x == x_ref);

  b = sw::LexLsSolver{};  // a moved-from solver takes a new one
  EXPECT_EQ(b.solve(pb).info.status, sw::Status::Solved);
  EXPECT_TRUE(b.result().x == x_ref);
}
