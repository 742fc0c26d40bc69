// The crowd models against their defining equations (docs/crowds.md): the
// social force model's relaxation 1 - exp(-t / tau), exponential repulsion,
// anisotropy, body force, walls, robot and group attraction; ORCA's
// half-plane against a brute-force velocity obstacle, its linear programs
// against a brute-force grid, head-on agents; the generator's groups and
// standing people; determinism; the scenario keys; the evaluator's files.
#include "checker_util.hpp"
#include "fake_drivers.hpp"

#include "safewalk/obstacles/map_description.hpp"
#include "safewalk/obstacles/obstacle_map.hpp"
#include "safewalk/sim/crowd.hpp"
#include "safewalk/sim/crowd_models.hpp"
#include "safewalk/sim/eval_io.hpp"
#include "safewalk/sim/evaluation.hpp"
#include "safewalk/planner/planner.hpp"
#include "safewalk/sim/in_process_driver.hpp"
#include "safewalk/sim/run_log.hpp"
#include "safewalk/sim/scenario.hpp"
#include "safewalk/sim/world.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

using namespace safewalk;
using namespace safewalk::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;
const RobotDisc kFarRobot{Vec2(1000.0, 1000.0), Vec2::Zero(), 0.5};  // felt by nobody

Person person(std::uint32_t id, const Vec2& x, const Vec2& v, double r = 0.5) {
  Person p;
  p.id = id;
  p.position = x;
  p.velocity = v;
  p.radius = r;
  return p;
}

CrowdModelParams social_force_params() {
  CrowdModelParams p;
  p.kind = CrowdModelKind::SocialForce;
  return p;
}

// Velocity after one sub-step h of a person at rest who wants to stay at
// rest, under a constant force f: tau (1 - exp(-h / tau)) f (the driving
// term integrated exactly).
Vec2 one_substep_velocity(const SocialForceParams& p, const Vec2& f) {
  return p.relaxation_time * (1.0 - std::exp(-p.substep / p.relaxation_time)) * f;
}

// A wall along y whose face towards -x is at x = face (m), from y = -3 to 3.
std::shared_ptr<const obstacles::ObstacleMap> wall_at(double face) {
  const std::string yaml = "resolution: 0.05\nbounds: {min: [-4, -4, -0.05], max: [8, 4, 2.5]}\n"
                           "floor: {thickness: 0.05}\nobstacles:\n  - {type: wall, from: [" +
                           std::to_string(face + 0.1) + ", -3.0], to: [" + std::to_string(face + 0.1) +
                           ", 3.0], thickness: 0.2, height: 2.0}\n";
  const auto tree = obstacles::build_octree(obstacles::parse_map_description(yaml, "wall"));
  return obstacles::make_map(*tree, obstacles::MapOptions{}, "wall");
}

}  // namespace

// ---- social force ---------------------------------------------------------------

TEST(SocialForce, AlonePersonRelaxesToTheDesiredVelocity) {
  const CrowdModelParams params = social_force_params();
  const Vec2 v0(1.1, -0.3);
  std::vector<Person> people{person(1, Vec2::Zero(), Vec2::Zero())};
  auto model = make_crowd_model(params, {{v0, 0}}, nullptr);
  const double tau = params.social_force.relaxation_time;
  Vec2 x_expected = Vec2::Zero();
  for (int k = 1; k <= 30; ++k) {
    model->step(people, kFarRobot, 0.1);
    const double t = 0.1 * k;
    const Vec2 v_expected = v0 * (1.0 - std::exp(-t / tau));  // dv/dt = (v0 - v) / tau, v(0) = 0
    EXPECT_NEAR((people[0].velocity - v_expected).norm(), 0.0, 1e-12) << "t = " << t;
    // x(t) = v0 (t - tau (1 - e^{-t/tau})), integrated by sub-steps of h: O(h) off.
    x_expected = v0 * (t - tau * (1.0 - std::exp(-t / tau)));
    EXPECT_NEAR((people[0].position - x_expected).norm(), 0.0, v0.norm() * params.social_force.substep);
  }
}

TEST(SocialForce, AnisotropyWeightAt0And90And180Degrees) {
  constexpr double kLambda = 0.3;
  const Vec2 heading(1.0, 0.0);
  // normal: from the other towards the person. Other ahead: normal = -heading.
  EXPECT_DOUBLE_EQ(social_force::anisotropy_weight(kLambda, heading, Vec2(-1.0, 0.0)), 1.0);
  EXPECT_DOUBLE_EQ(social_force::anisotropy_weight(kLambda, heading, Vec2(1.0, 0.0)), kLambda);
  EXPECT_DOUBLE_EQ(social_force::anisotropy_weight(kLambda, heading, Vec2(0.0, 1.0)), kLambda + (1 - kLambda) / 2);
  EXPECT_DOUBLE_EQ(social_force::anisotropy_weight(kLambda, Vec2::Zero(), Vec2(1.0, 0.0)), 1.0);
}

TEST(SocialForce, RepulsionIsAExpOfTheGapAlongTheNormal) {
  SocialForceParams p;
  const double d = 1.3, ri = 0.5, rj = 0.4;
  const Vec2 xi(0.2, -0.1), dir = Vec2(std::cos(0.7), std::sin(0.7));
  const Vec2 xj = xi + d * dir;  // normal n = (xi - xj) / d = -dir
  // i walks towards j: phi = 0, w = 1.
  const Vec2 f = social_force::pair_force(p, xi, 0.8 * dir, ri, dir, xj, Vec2::Zero(), rj);
  const Vec2 expected = p.strength * std::exp((ri + rj - d) / p.range) * (-dir);
  EXPECT_NEAR((f - expected).norm(), 0.0, 1e-12 * expected.norm());
  // j behind i (i walks away from j): w = lambda.
  const Vec2 behind = social_force::pair_force(p, xi, -0.8 * dir, ri, -dir, xj, Vec2::Zero(), rj);
  EXPECT_NEAR((behind - p.anisotropy * expected).norm(), 0.0, 1e-12 * expected.norm());
}

TEST(SocialForce, BodyForceAndFrictionOnContact) {
  SocialForceParams p;
  const double ri = 0.5, rj = 0.5, d = 0.9;  // 0.1 m overlap
  const Vec2 xi(0.0, 0.0), xj(0.0, d);       // n = (0, -1), t = (1, 0)
  const Vec2 vi(0.2, 0.0), vj(-0.3, 0.0);    // (v_j - v_i) . t = -0.5
  const Vec2 f = social_force::pair_force(p, xi, vi, ri, Vec2::Zero(), xj, vj, rj);
  const Vec2 n(0.0, -1.0), t(1.0, 0.0);
  const Vec2 expected = (p.strength * std::exp(0.1 / p.range) + p.body_stiffness * 0.1) * n +
                        p.friction * 0.1 * (-0.5) * t;
  EXPECT_NEAR((f - expected).norm(), 0.0, 1e-9 * expected.norm());
}

TEST(SocialForce, TwoPeopleRepelInTheModelAsTheFormulaSays) {
  // Two standing people 1.2 m apart: after one sub-step each moves at
  // tau (1 - e^{-h/tau}) A exp((r - d)/B) away from the other (w = 1: no heading).
  CrowdModelParams params = social_force_params();
  params.social_force.body_stiffness = 0.0;
  const double d = 1.2;
  std::vector<Person> people{person(1, Vec2::Zero(), Vec2::Zero()), person(2, Vec2(d, 0.0), Vec2::Zero())};
  auto model = make_crowd_model(params, {{Vec2::Zero(), 0}, {Vec2::Zero(), 0}}, nullptr);
  model->step(people, kFarRobot, params.social_force.substep);
  const SocialForceParams& p = params.social_force;
  const Vec2 f(-p.strength * std::exp((1.0 - d) / p.range), 0.0);
  EXPECT_NEAR((people[0].velocity - one_substep_velocity(p, f)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((people[1].velocity + one_substep_velocity(p, f)).norm(), 0.0, 1e-12);
}

TEST(SocialForce, TheRobotIsAPersonOfRadiusDRobot) {
  CrowdModelParams params = social_force_params();
  const double d = 1.4, robot_radius = 0.7;
  std::vector<Person> people{person(1, Vec2::Zero(), Vec2::Zero(), 0.5)};
  auto model = make_crowd_model(params, {{Vec2::Zero(), 0}}, nullptr);
  model->step(people, RobotDisc{Vec2(0.0, d), Vec2::Zero(), robot_radius}, params.social_force.substep);
  const SocialForceParams& p = params.social_force;
  const Vec2 f(0.0, -p.strength * std::exp((0.5 + robot_radius - d) / p.range));
  EXPECT_NEAR((people[0].velocity - one_substep_velocity(p, f)).norm(), 0.0, 1e-12);
}

TEST(SocialForce, WallRepulsionFromTheNearestWallPoint) {
  constexpr double kFace = 2.0;  // on the 0.05 m voxel grid
  CrowdModelParams params = social_force_params();
  params.social_force.wall_range = 0.3;  // a gentle exponential
  const double gap = 0.8;                // axis to the face
  std::vector<Person> people{person(1, Vec2(kFace - gap, 0.4), Vec2::Zero(), 0.5)};
  auto model = make_crowd_model(params, {{Vec2::Zero(), 0}}, wall_at(kFace));
  model->step(people, kFarRobot, params.social_force.substep);
  const SocialForceParams& p = params.social_force;
  const Vec2 f(-p.wall_strength * std::exp((0.5 - gap) / p.wall_range), 0.0);
  EXPECT_NEAR((people[0].velocity - one_substep_velocity(p, f)).norm(), 0.0, 1e-9);
}

TEST(SocialForce, GroupMembersArePulledToTheirCentre) {
  CrowdModelParams params = social_force_params();
  params.social_force.strength = 0.0;  // only the group's attraction acts
  params.social_force.body_stiffness = 0.0;
  params.social_force.friction = 0.0;
  const double half = 1.5;             // m from the centre, beyond the threshold (0.6 m for 2)
  std::vector<Person> people{person(1, Vec2(0.0, -half), Vec2::Zero()), person(2, Vec2(0.0, half), Vec2::Zero()),
                             person(3, Vec2(5.0, 0.0), Vec2::Zero())};
  auto model = make_crowd_model(params, {{Vec2::Zero(), 7}, {Vec2::Zero(), 7}, {Vec2::Zero(), 0}}, nullptr);
  model->step(people, kFarRobot, params.social_force.substep);
  const SocialForceParams& p = params.social_force;
  EXPECT_NEAR((people[0].velocity - one_substep_velocity(p, Vec2(0.0, p.group_attraction))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((people[1].velocity - one_substep_velocity(p, Vec2(0.0, -p.group_attraction))).norm(), 0.0, 1e-12);
  EXPECT_EQ(people[2].velocity, Vec2::Zero());  // alone: no pull
  // Within the threshold: no pull.
  std::vector<Person> close{person(1, Vec2(0.0, -0.25), Vec2::Zero()), person(2, Vec2(0.0, 0.25), Vec2::Zero())};
  auto model2 = make_crowd_model(params, {{Vec2::Zero(), 7}, {Vec2::Zero(), 7}}, nullptr);
  model2->step(close, kFarRobot, params.social_force.substep);
  EXPECT_EQ(close[0].velocity, Vec2::Zero());
}

TEST(SocialForce, SpeedIsCappedAtTheFactorOfTheDesiredSpeed) {
  CrowdModelParams params = social_force_params();
  const Vec2 v0(0.5, 0.0);
  // Pushed hard from behind by the robot right at contact.
  std::vector<Person> people{person(1, Vec2::Zero(), v0)};
  auto model = make_crowd_model(params, {{v0, 0}}, nullptr);
  for (int k = 0; k < 10; ++k) {
    model->step(people, RobotDisc{people[0].position - Vec2(1.0, 0.0), Vec2(0.5, 0.0), 0.5}, 0.1);
    EXPECT_LE(people[0].velocity.norm(), params.max_speed_factor * v0.norm() + 1e-12);
  }
  EXPECT_NEAR(people[0].velocity.norm(), params.max_speed_factor * v0.norm(), 1e-9);  // the cap binds
}

// ---- ORCA -------------------------------------------------------------------------

namespace {

// Whether relative velocity v leads to a collision within the horizon:
// min over t in [0, horizon] of |v t - p| < r (the truncated velocity obstacle).
bool in_velocity_obstacle(const Vec2& v, const Vec2& p, double r, double horizon) {
  const double vv = v.squaredNorm();
  const double t = vv > 0.0 ? std::clamp(v.dot(p) / vv, 0.0, horizon) : 0.0;
  return (v * t - p).norm() < r;
}

// The smallest change u of v that leaves the velocity obstacle, by search
// over 7200 directions and bisection along each.
Vec2 brute_force_exit(const Vec2& v, const Vec2& p, double r, double horizon) {
  Vec2 best(10.0, 0.0);  // more than any exit of the test's cases
  for (int k = 0; k < 7200; ++k) {
    const double a = 2.0 * kPi * k / 7200;
    const Vec2 dir(std::cos(a), std::sin(a));
    double lo = 0.0, hi = 0.0;
    while (hi < best.norm() + 0.01 && in_velocity_obstacle(v + hi * dir, p, r, horizon)) hi += 0.01;
    if (hi == 0.0) return Vec2::Zero();  // v is outside
    if (hi >= best.norm() + 0.01) continue;  // farther than the best (the cone is unbounded)
    lo = hi - 0.01;
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      (in_velocity_obstacle(v + mid * dir, p, r, horizon) ? lo : hi) = mid;
    }
    if (hi < best.norm()) best = hi * dir;
  }
  return best;
}

double violation(const orca::Line& l, const Vec2& v) {
  return l.direction.x() * (l.point.y() - v.y()) - l.direction.y() * (l.point.x() - v.x());
}

}  // namespace

TEST(Orca, HalfPlaneOfTwoHeadOnAgentsIsHalfTheWayOutOfTheVelocityObstacle) {
  const double horizon = 2.0, r = 0.5;
  const Vec2 xa(0.0, 0.0), va(1.0, 0.0), xb(4.0, 0.3), vb(-1.0, 0.0);
  const orca::Line line = orca::half_plane(xa, va, r, xb, vb, r, horizon, 0.5, 0.05);
  const Vec2 u = brute_force_exit(va - vb, xb - xa, 2 * r, horizon);
  ASSERT_GT(u.norm(), 0.1);  // head-on: they would collide
  // The line passes through v_A + u / 2 with outward normal u / |u|.
  const Vec2 half = va + 0.5 * u;
  EXPECT_NEAR(violation(line, half), 0.0, 1e-3);
  const Vec2 normal(-line.direction.y(), line.direction.x());
  EXPECT_NEAR((normal - u.normalized()).norm(), 0.0, 2e-3);
  // B's half-plane is the mirror one: B takes the other half.
  const orca::Line other = orca::half_plane(xb, vb, r, xa, va, r, horizon, 0.5, 0.05);
  EXPECT_NEAR(violation(other, vb - 0.5 * u), 0.0, 1e-3);
}

TEST(Orca, HalfPlaneWhenTheAgentsAreOutsideTheCutOffIsSatisfiedByTheirVelocity) {
  // Far apart and slow: v_A - v_B is outside the truncated cone, the line
  // lets v_A (u points into the obstacle, the line is behind v_A).
  const orca::Line line = orca::half_plane(Vec2::Zero(), Vec2(0.1, 0.0), 0.5, Vec2(10.0, 0.0), Vec2::Zero(), 0.5,
                                           2.0, 0.5, 0.05);
  EXPECT_LE(violation(line, Vec2(0.1, 0.0)), 0.0);
}

TEST(Orca, SolveIsInEveryHalfPlaneAndTheClosestToThePreferredVelocity) {
  PortableRng rng(11);
  constexpr double kMaxSpeed = 1.5, kGrid = 0.01;
  int feasible = 0, infeasible = 0;
  for (int trial = 0; trial < 120; ++trial) {
    std::vector<orca::Line> lines(2 + trial % 6);
    for (auto& l : lines) {
      const double a = rng.uniform(0.0, 2.0 * kPi);
      l.direction = Vec2(std::cos(a), std::sin(a));
      const double px = rng.uniform(-1.2, 1.2);
      const double py = rng.uniform(-1.2, 1.2);
      l.point = Vec2(px, py);
    }
    const double qx = rng.uniform(-2.0, 2.0);
    const double qy = rng.uniform(-2.0, 2.0);
    const Vec2 preferred(qx, qy);
    bool was_infeasible = false;
    const Vec2 v = orca::solve(lines, 0, kMaxSpeed, preferred, &was_infeasible);
    EXPECT_LE(v.norm(), kMaxSpeed + 1e-9);
    auto worst = [&](const Vec2& x) {
      double m = 0.0;
      for (const auto& l : lines) m = std::max(m, violation(l, x));
      return m;
    };
    // Brute force over the disc.
    double best_distance = 1e9, best_worst = 1e9;
    bool grid_feasible = false;
    for (double x = -kMaxSpeed; x <= kMaxSpeed; x += kGrid)
      for (double y = -kMaxSpeed; y <= kMaxSpeed; y += kGrid) {
        const Vec2 g(x, y);
        if (g.norm() > kMaxSpeed) continue;
        const double w = worst(g);
        best_worst = std::min(best_worst, w);
        if (w <= 0.0) {
          grid_feasible = true;
          best_distance = std::min(best_distance, (g - preferred).norm());
        }
      }
    if (!was_infeasible) {
      ++feasible;
      EXPECT_LE(worst(v), 1e-9) << "trial " << trial;
      // No point of the grid within the half-planes is closer to the preferred velocity.
      if (grid_feasible) {
        EXPECT_LE((v - preferred).norm(), best_distance + 1e-9) << "trial " << trial;
      }
    } else {
      ++infeasible;
      EXPECT_FALSE(grid_feasible) << "trial " << trial;
      // 3-D LP: no point of the grid has a smaller largest violation.
      EXPECT_LE(worst(v), best_worst + 1e-9) << "trial " << trial;
    }
  }
  EXPECT_GT(feasible, 20);
  EXPECT_GT(infeasible, 5);
}

TEST(Orca, HardLinesHoldWhenTheSoftOnesCannot) {
  // Soft: v_x >= 1 and v_x <= -1 (contradictory); hard: v_y >= 0.5.
  std::vector<orca::Line> lines(3);
  lines[0] = {Vec2(0.0, 0.5), Vec2(1.0, 0.0)};   // left of +x direction: y >= 0.5
  lines[1] = {Vec2(1.0, 0.0), Vec2(0.0, -1.0)};  // left of -y direction: x >= 1
  lines[2] = {Vec2(-1.0, 0.0), Vec2(0.0, 1.0)};  // left of +y direction: x <= -1
  bool infeasible = false;
  const Vec2 v = orca::solve(lines, 1, 2.0, Vec2(0.0, -1.0), &infeasible);
  EXPECT_TRUE(infeasible);
  EXPECT_GE(v.y(), 0.5 - 1e-9);
  EXPECT_NEAR(v.x(), 0.0, 1e-9);  // both soft lines violated by 1, the least possible
}

TEST(Orca, TwoAgentsHeadOnDoNotCollide) {
  for (const double offset : {0.0, 0.05, 0.4, -0.2}) {
    CrowdModelParams params;
    params.kind = CrowdModelKind::Orca;
    std::vector<Person> people{person(1, Vec2(-5.0, 0.0), Vec2(1.0, 0.0)),
                               person(2, Vec2(5.0, offset), Vec2(-1.0, 0.0))};
    auto model = make_crowd_model(params, agents_of(people, {}), nullptr);
    double closest = 1e9;
    for (int k = 0; k < 150; ++k) {
      model->step(people, kFarRobot, 0.1);
      closest = std::min(closest, (people[0].position - people[1].position).norm());
    }
    EXPECT_GE(closest, 1.0 - 1e-6) << "offset " << offset;
    // Exactly on one line, nothing breaks the symmetry: they stop face to
    // face (docs/crowds.md). Otherwise they pass each other.
    if (offset == 0.0) continue;
    EXPECT_GT(people[0].position.x(), 4.0) << "offset " << offset;
    EXPECT_LT(people[1].position.x(), -4.0) << "offset " << offset;
  }
}

TEST(Orca, PeopleAvoidTheRobotTheyAreWalkingInto) {
  CrowdModelParams params;
  params.kind = CrowdModelKind::Orca;
  std::vector<Person> people{person(1, Vec2(6.0, 0.1), Vec2(-0.8, 0.0))};
  auto model = make_crowd_model(params, agents_of(people, {}), nullptr);
  RobotDisc robot{Vec2::Zero(), Vec2(0.5, 0.0), 0.5};
  double closest = 1e9;
  for (int k = 0; k < 120; ++k) {
    model->step(people, robot, 0.1);
    robot.position += 0.1 * robot.velocity;  // the robot walks on, not avoiding
    closest = std::min(closest, (people[0].position - robot.position).norm());
  }
  EXPECT_GE(closest, 1.0 - 1e-6);
}

// ---- the generator, determinism, the inattentive crowd, scenarios ----------------

TEST(CrowdMix, GroupsWalkSideBySideWithOneVelocity) {
  CrowdGeneratorParams g;
  g.persons = 40;
  g.seed = 5;
  g.mix.group_size_weights = {0.0, 1.0, 1.0};  // pairs and triples
  g.mix.group_spacing = 1.3;
  std::vector<std::uint32_t> groups;
  const auto people = generate_crowd(g, 1, &groups, 10);
  ASSERT_EQ(people.size(), 40u);
  ASSERT_EQ(groups.size(), 40u);
  std::size_t i = 0;
  std::uint32_t expected_group = 10;
  while (i < people.size()) {
    std::size_t end = i;
    while (end < people.size() && groups[end] == groups[i]) ++end;
    const std::size_t size = end - i;
    if (groups[i] == 0)
      EXPECT_TRUE(size == 1 && end == people.size()) << "unit at " << i;  // only the last may be cut to 1
    else
      EXPECT_EQ(groups[i], expected_group++);
    EXPECT_LE(size, 3u);
    for (std::size_t k = i + 1; k < end; ++k) {
      EXPECT_EQ(people[k].velocity, people[i].velocity);
      const Vec2 step = people[k].position - people[k - 1].position;
      EXPECT_NEAR(step.norm(), 1.3, 1e-12);
      EXPECT_NEAR(step.dot(people[i].velocity), 0.0, 1e-12);  // side by side
    }
    i = end;
  }
}

TEST(CrowdMix, StandingFractionGivesStandingPeople) {
  CrowdGeneratorParams g;
  g.persons = 400;
  g.area = {2.0, -40.0, 60.0, 40.0};
  g.mix.standing_fraction = 0.25;
  const auto people = generate_crowd(g);
  int standing = 0;
  for (const auto& p : people) standing += p.velocity == Vec2::Zero() ? 1 : 0;
  EXPECT_NEAR(standing / 400.0, 0.25, 0.07);  // binomial: 3 sigma ~ 0.065
  g.mix.standing_fraction = 1.0;
  for (const auto& p : generate_crowd(g)) EXPECT_EQ(p.velocity, Vec2::Zero());
}

TEST(CrowdMix, TheDefaultsDrawTheCrowdOfSection82) {
  // Per person: x, y (redrawn when on the robot), v_y: the sequence written out.
  CrowdGeneratorParams g;
  g.seed = 3;
  const auto people = generate_crowd(g);
  PortableRng rng(3);
  for (const auto& p : people) {
    Vec2 x;
    do {
      const double px = rng.uniform(2.0, 12.0);
      const double py = rng.uniform(-4.0, 4.0);
      x = Vec2(px, py);
    } while (x.norm() < 1.0);
    EXPECT_EQ(p.position, x);
    EXPECT_EQ(p.velocity, Vec2(-0.5, rng.normal(0.0, 0.2)));
  }
}

TEST(CrowdModels, InattentiveIsConstantVelocity) {
  CrowdGeneratorParams g;
  g.seed = 9;
  auto a = generate_crowd(g);
  auto b = a;
  auto model = make_crowd_model(CrowdModelParams{}, agents_of(a, {}), nullptr);
  for (int k = 0; k < 20; ++k) {
    model->step(a, RobotDisc{Vec2(3.0, 0.0), Vec2(0.5, 0.0), 0.5}, 0.1);
    move_crowd(b, 0.1);
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position);
    EXPECT_EQ(a[i].velocity, b[i].velocity);
  }
}

TEST(CrowdModels, SameSeedSameTracks) {
  for (const auto kind : {CrowdModelKind::SocialForce, CrowdModelKind::Orca}) {
    auto run = [&](std::uint64_t seed) {
      CrowdGeneratorParams g;
      g.seed = seed;
      g.persons = 16;
      g.mix.group_size_weights = {3.0, 2.0, 1.0};
      g.mix.standing_fraction = 0.2;
      std::vector<std::uint32_t> groups;
      auto people = generate_crowd(g, 1, &groups);
      CrowdModelParams params;
      params.kind = kind;
      auto model = make_crowd_model(params, agents_of(people, groups), wall_at(6.0));
      RobotDisc robot{Vec2::Zero(), Vec2(0.4, 0.0), 0.5};
      std::vector<Vec2> track;
      for (int k = 0; k < 50; ++k) {
        model->step(people, robot, 0.1);
        robot.position += 0.1 * robot.velocity;
        for (const auto& p : people) track.push_back(p.position);
      }
      return track;
    };
    const auto first = run(4), again = run(4), other = run(5);
    ASSERT_EQ(first.size(), again.size());
    for (std::size_t i = 0; i < first.size(); ++i) ASSERT_EQ(first[i], again[i]) << to_string(kind);
    EXPECT_NE(first.back(), other.back()) << to_string(kind);
  }
}

TEST(CrowdModels, NamesAndValidation) {
  for (const auto kind : {CrowdModelKind::Inattentive, CrowdModelKind::SocialForce, CrowdModelKind::Orca})
    EXPECT_EQ(parse_crowd_model(to_string(kind)), kind);
  EXPECT_FALSE(parse_crowd_model("helbing"));
  CrowdModelParams p;
  EXPECT_EQ(validate(p), "");
  p.orca.robot_responsibility = 0.2;
  EXPECT_NE(validate(p).find("orca.robot_responsibility"), std::string::npos);
  EXPECT_THROW(make_crowd_model(p, {}, nullptr), std::invalid_argument);
}

TEST(CrowdScenario, ModelKeysAndGroupsAreRead) {
  const Scenario s = parse_scenario(
      "crowd:\n"
      "  model: orca\n"
      "  max_speed_factor: 1.2\n"
      "  orca: {time_horizon: 3.0, robot_responsibility: 0.75}\n"
      "  social_force: {anisotropy: 0.4}\n"
      "  people:\n"
      "    - {id: 1, position: [5, 0], velocity: [-0.5, 0], group: 2}\n"
      "    - {id: 2, position: [5, 1.2], velocity: [-0.5, 0], group: 2}\n"
      "  generator: {persons: 6, group_sizes: [1, 1], group_spacing: 1.5, standing_fraction: 0.5}\n",
      "t.yaml");
  EXPECT_EQ(s.crowd_model.kind, CrowdModelKind::Orca);
  EXPECT_DOUBLE_EQ(s.crowd_model.max_speed_factor, 1.2);
  EXPECT_DOUBLE_EQ(s.crowd_model.orca.time_horizon, 3.0);
  EXPECT_DOUBLE_EQ(s.crowd_model.orca.robot_responsibility, 0.75);
  EXPECT_DOUBLE_EQ(s.crowd_model.social_force.anisotropy, 0.4);
  ASSERT_TRUE(s.generator);
  EXPECT_EQ(s.generator->mix.group_size_weights, (std::vector<double>{1.0, 1.0}));
  EXPECT_DOUBLE_EQ(s.generator->mix.group_spacing, 1.5);
  EXPECT_DOUBLE_EQ(s.generator->mix.standing_fraction, 0.5);
  std::vector<std::uint32_t> groups;
  const auto people = initial_crowd(s, &groups);
  ASSERT_EQ(groups.size(), people.size());
  EXPECT_EQ(groups[0], 2u);
  EXPECT_EQ(groups[1], 2u);
  for (std::size_t i = 2; i < groups.size(); ++i) EXPECT_TRUE(groups[i] == 0 || groups[i] >= 3) << i;
}

TEST(CrowdScenario, BadModelKeysAreOneClearError) {
  auto error = [](const std::string& yaml) {
    try {
      (void)parse_scenario(yaml, "bad.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("crowd: {model: helbing}\n").find("'crowd.model'"), std::string::npos);
  EXPECT_NE(error("crowd: {model: orca, orca: {time_horizon: -1}}\n").find("crowd.orca.time_horizon"),
            std::string::npos);
  EXPECT_NE(error("crowd: {social_force: {anisotropy: 2}}\n").find("crowd.social_force.anisotropy"),
            std::string::npos);
  EXPECT_NE(error("crowd: {generator: {persons: 3, standing_fraction: 1.5}}\n").find("standing_fraction"),
            std::string::npos);
  EXPECT_NE(error("crowd: {social_force: {bogus: 1}}\n").find("bogus"), std::string::npos);
}

TEST(CrowdScenario, TheShippedSocialCrowdWalksWithThePlannerAndItsLogPassesTheChecker) {
  Scenario s = load_scenario(std::string(SAFEWALK_SOURCE_DIR) + "/config/scenarios/social_crowd.yaml");
  EXPECT_EQ(s.crowd_model.kind, CrowdModelKind::SocialForce);
  ASSERT_TRUE(s.generator);
  EXPECT_GT(s.generator->mix.standing_fraction, 0.0);
  EXPECT_GE(s.generator->mix.group_size_weights.size(), 2u);
  std::vector<std::uint32_t> groups;
  (void)initial_crowd(s, &groups);
  EXPECT_TRUE(std::any_of(groups.begin(), groups.end(), [](std::uint32_t g) { return g != 0; }));
  s.duration = 3.0;  // the first seconds: the crowd model, the planner, the log
  const planner::PlannerConfig config;
  World world(s, config);
  planner::Planner planner(config, world.map());
  InProcessDriver driver(planner);
  const auto file = sim::testing::scratch_dir("crowd-shipped") / "social_crowd.jsonl";
  std::ofstream out(file);
  RunLogWriter log(out);
  const RunResult r = world.run(driver, &log);
  out.close();
  EXPECT_EQ(r.failure, FailureKind::None) << r.failure_detail;
  const auto check = sim::testing::check_runlog(file.string());
  EXPECT_EQ(check.status, 0) << check.output;
}

TEST(CrowdEval, ModelAndGroupsReachTheScenarioAndSurviveTheOutputFolder) {
  EvalParams p;
  p.crowds = 2;
  p.crowd_model.kind = CrowdModelKind::Orca;
  p.crowd_model.orca.time_horizon = 3.5;
  p.crowd_mix.group_size_weights = {1.0, 1.0, 1.0};
  p.crowd_mix.standing_fraction = 0.2;
  std::vector<CrowdRecord> crowds{make_crowd(p, 0), make_crowd(p, 1)};
  ASSERT_EQ(crowds[0].groups.size(), crowds[0].people.size());
  const Scenario s = eval_scenario(p, crowds[0]);
  EXPECT_EQ(s.crowd_model.kind, CrowdModelKind::Orca);
  EXPECT_EQ(s.people_groups, crowds[0].groups);

  const std::string dir = ::testing::TempDir() + "crowd_eval_io";
  std::vector<RunRow> rows(2);
  rows[1].index = 1;
  write_outputs(dir, p, crowds, rows);
  const EvalParams back = read_params(dir);
  EXPECT_EQ(back.crowd_model.kind, CrowdModelKind::Orca);
  EXPECT_DOUBLE_EQ(back.crowd_model.orca.time_horizon, 3.5);
  EXPECT_EQ(back.crowd_mix.group_size_weights, p.crowd_mix.group_size_weights);
  EXPECT_DOUBLE_EQ(back.crowd_mix.standing_fraction, 0.2);
  const CrowdRecord crowd = read_crowd(dir, 1);
  EXPECT_EQ(crowd.groups, crowds[1].groups);
  EXPECT_EQ(make_crowd(back, 1).people.size(), crowd.people.size());

  // The thesis's crowd: nobody in a group, nothing recorded.
  EXPECT_TRUE(make_crowd(EvalParams{}, 0).groups.empty());
}

TEST(CrowdWorld, PeopleWhoSeeTheRobotStepAsideAndTheLogPassesTheChecker) {
  // A person walking at the standing robot, 0.3 m off its axis: the
  // inattentive one walks into it; the others see it and avoid it.
  const auto dir = sim::testing::scratch_dir("crowd-world");
  for (const auto kind : {CrowdModelKind::Inattentive, CrowdModelKind::SocialForce, CrowdModelKind::Orca}) {
    Scenario s = make_walk_scenario(Vec2::Zero(), 12.0);
    s.name = std::string("walk_into_") + to_string(kind);
    s.people.push_back(person(4, Vec2(4.0, 0.3), Vec2(-0.5, 0.0)));
    s.crowd_model.kind = kind;
    sim::testing::ScriptedDriver driver;  // zero jerk: the robot stands
    const auto file = dir / (s.name + ".jsonl");
    std::ofstream out(file);
    RunLogWriter log(out);
    const RunResult r = World(s, planner::PlannerConfig{}).run(driver, &log);
    out.close();
    EXPECT_EQ(r.collision.has_value(), kind == CrowdModelKind::Inattentive) << to_string(kind);
    const auto header = sim::testing::read_lines(file).front();
    EXPECT_EQ(header.contains("crowd_model"), kind != CrowdModelKind::Inattentive) << to_string(kind);
    const auto check = sim::testing::check_runlog(file.string());
    EXPECT_EQ(check.status, 0) << to_string(kind) << ": " << check.output;
  }
}
