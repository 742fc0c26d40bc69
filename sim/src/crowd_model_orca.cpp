// ORCA: van den Berg, Guy, Lin & Manocha, "Reciprocal n-body collision
// avoidance", Robotics Research (ISRR 2009), Springer 2011.
//
// Every sub-step, for each person i (in the people's order, all from the
// state at the start of the sub-step): one half-plane ORCA_i|j per other
// person (responsibility 1/2), one for the robot (robot_responsibility), one
// for the nearest wall point (a static point, responsibility 1, hard); the
// new velocity is the one in the half-planes and the disc |v| <= v_max
// closest to the preferred velocity (the desired one), by the 2-D linear
// program, or when the half-planes leave nothing, the 3-D linear program
// (section 5.2 of the paper). Then x_i <- x_i + h v_i.
#include "safewalk/sim/crowd_models.hpp"

#include "crowd_model_parts.hpp"

#include <cmath>

namespace safewalk::sim {

namespace orca {

namespace {

constexpr double kParallel = 1e-12;  // |det| of two unit directions below which lines are parallel

double det(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool violates(const Line& line, const Vec2& v) { return det(line.direction, v - line.point) < 0.0; }

// Optimum on line `i` within the disc and the lines before it: the closest
// point to `target` (or, `along_direction`, the farthest along the unit
// vector `target`). False when the segment left is empty.
bool on_line(const std::vector<Line>& lines, std::size_t i, double radius, const Vec2& target,
             bool along_direction, Vec2& result) {
  const Line& line = lines[i];
  // Points line.point + t direction inside the disc: t in [t_left, t_right].
  const double dot = line.point.dot(line.direction);
  const double disc = dot * dot + radius * radius - line.point.squaredNorm();
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  double t_left = -dot - root, t_right = -dot + root;
  for (std::size_t j = 0; j < i; ++j) {
    const double denominator = det(line.direction, lines[j].direction);
    const double numerator = det(lines[j].direction, line.point - lines[j].point);
    if (std::abs(denominator) <= kParallel) {
      if (numerator < 0.0) return false;  // parallel, and line i lies outside line j
      continue;
    }
    const double t = numerator / denominator;
    if (denominator >= 0.0)
      t_right = std::min(t_right, t);  // line j bounds line i on the right
    else
      t_left = std::max(t_left, t);
    if (t_left > t_right) return false;
  }
  double t;
  if (along_direction)
    t = target.dot(line.direction) > 0.0 ? t_right : t_left;
  else
    t = std::clamp(line.direction.dot(target - line.point), t_left, t_right);
  result = line.point + t * line.direction;
  return true;
}

// The 2-D linear program over lines [0, n): returns n when every line holds
// (result optimal), else the index of the line that failed (result: the
// optimum of the lines before it).
std::size_t program_2d(const std::vector<Line>& lines, double radius, const Vec2& target, bool along_direction,
                       Vec2& result) {
  if (along_direction)
    result = target * radius;
  else if (target.squaredNorm() > radius * radius)
    result = target.normalized() * radius;
  else
    result = target;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!violates(lines[i], result)) continue;
    const Vec2 kept = result;
    if (!on_line(lines, i, radius, target, along_direction, result)) {
      result = kept;
      return i;
    }
  }
  return lines.size();
}

// The 3-D linear program from line `failed` on: minimise the largest
// violation of the soft lines, keeping the hard ones [0, hard).
void program_3d(const std::vector<Line>& lines, std::size_t hard, std::size_t failed, double radius,
                Vec2& result) {
  double distance = 0.0;  // the largest violation so far
  for (std::size_t i = failed; i < lines.size(); ++i) {
    if (det(lines[i].direction, lines[i].point - result) <= distance) continue;
    // Lines where line i's violation equals line j's, for every soft j < i.
    std::vector<Line> projected(lines.begin(), lines.begin() + static_cast<std::ptrdiff_t>(hard));
    for (std::size_t j = hard; j < i; ++j) {
      Line line;
      const double d = det(lines[i].direction, lines[j].direction);
      if (std::abs(d) <= kParallel) {
        if (lines[i].direction.dot(lines[j].direction) > 0.0) continue;  // same direction: j never binds first
        line.point = 0.5 * (lines[i].point + lines[j].point);
      } else {
        line.point = lines[i].point +
                     (det(lines[j].direction, lines[i].point - lines[j].point) / d) * lines[i].direction;
      }
      line.direction = (lines[j].direction - lines[i].direction).normalized();
      projected.push_back(line);
    }
    const Vec2 kept = result;
    // Farthest into line i: along its inward normal.
    const Vec2 inward(-lines[i].direction.y(), lines[i].direction.x());
    if (program_2d(projected, radius, inward, true, result) < projected.size())
      result = kept;  // only by rounding: the point kept is the best known
    distance = det(lines[i].direction, lines[i].point - result);
  }
}

}  // namespace

Line half_plane(const Vec2& xi, const Vec2& vi, double ri, const Vec2& xj, const Vec2& vj, double rj,
                double horizon, double responsibility, double dt) {
  const Vec2 p = xj - xi;  // relative position
  const Vec2 v = vi - vj;  // relative velocity
  const double r = ri + rj;
  const double dist2 = p.squaredNorm();
  Line line;
  Vec2 u;
  if (dist2 > r * r) {
    // The cone's apex is cut off by the disc of centre p / horizon, radius r / horizon.
    const Vec2 w = v - p / horizon;
    const double w2 = w.squaredNorm();
    const double dot = w.dot(p);
    if (dot < 0.0 && dot * dot > r * r * w2) {
      // Closest boundary point on the cut-off circle.
      const double wl = std::sqrt(w2);
      const Vec2 unit = w / wl;
      line.direction = Vec2(unit.y(), -unit.x());
      u = (r / horizon - wl) * unit;
    } else {
      // Closest boundary point on a leg (tangent from the origin to the disc of centre p, radius r).
      const double leg = std::sqrt(dist2 - r * r);
      if (det(p, w) > 0.0)
        line.direction = Vec2(p.x() * leg - p.y() * r, p.x() * r + p.y() * leg) / dist2;  // left leg
      else
        line.direction = -Vec2(p.x() * leg + p.y() * r, -p.x() * r + p.y() * leg) / dist2;  // right leg
      u = v.dot(line.direction) * line.direction - v;
    }
  } else {
    // Overlap: leave the velocity obstacle of the time step.
    const Vec2 w = v - p / dt;
    const double wl = w.norm();
    const Vec2 unit = wl > 0.0 ? Vec2(w / wl) : Vec2(-p.normalized());
    line.direction = Vec2(unit.y(), -unit.x());
    u = (r / dt - wl) * unit;
  }
  line.point = vi + responsibility * u;
  return line;
}

Vec2 solve(const std::vector<Line>& lines, std::size_t hard, double max_speed, const Vec2& preferred,
           bool* infeasible) {
  Vec2 result;
  const std::size_t failed = program_2d(lines, max_speed, preferred, false, result);
  if (infeasible) *infeasible = failed < lines.size();
  if (failed < lines.size()) program_3d(lines, hard, failed, max_speed, result);
  return result;
}

}  // namespace orca

namespace detail {

namespace {

constexpr double kReciprocal = 0.5;  // each of two people takes half of the avoidance
constexpr double kWallRadius = 0.0;  // the nearest wall point is a point

class OrcaCrowd final : public AgentCrowd {
 public:
  OrcaCrowd(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
            const std::shared_ptr<const obstacles::ObstacleMap>& map)
      : AgentCrowd(params, std::move(agents), map, params.orca.wall_cutoff) {}

  void step(std::vector<Person>& people, const RobotDisc& robot, double dt) override {
    check_people(people, "orca");
    const OrcaParams& o = params_.orca;
    const int n = substeps(dt, o.substep);
    const double h = dt / n;
    velocities_.resize(people.size());
    for (int s = 0; s < n; ++s) {
      const Vec2 robot_position = robot_at(robot, s * h);
      for (std::size_t i = 0; i < people.size(); ++i) {
        const Person& me = people[i];
        lines_.clear();
        std::size_t hard = 0;
        if (const auto wall = walls_.nearest(me.position)) {
          lines_.push_back(orca::half_plane(me.position, me.velocity, me.radius, wall->point, Vec2::Zero(),
                                            kWallRadius, o.wall_time_horizon, 1.0, h));
          hard = 1;
        }
        for (std::size_t j = 0; j < people.size(); ++j)
          if (j != i)
            lines_.push_back(orca::half_plane(me.position, me.velocity, me.radius, people[j].position,
                                              people[j].velocity, people[j].radius, o.time_horizon, kReciprocal, h));
        lines_.push_back(orca::half_plane(me.position, me.velocity, me.radius, robot_position, robot.velocity,
                                          robot.radius, o.time_horizon, o.robot_responsibility, h));
        velocities_[i] = orca::solve(lines_, hard, v_max_[i], agents_[i].desired_velocity);
      }
      for (std::size_t i = 0; i < people.size(); ++i) {
        people[i].velocity = velocities_[i];
        people[i].position += h * velocities_[i];
      }
    }
  }

 private:
  std::vector<orca::Line> lines_;  // reused
  std::vector<Vec2> velocities_;
};

}  // namespace

std::unique_ptr<CrowdModel> make_orca(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
                                      const std::shared_ptr<const obstacles::ObstacleMap>& map) {
  return std::make_unique<OrcaCrowd>(params, std::move(agents), map);
}

}  // namespace detail

}  // namespace safewalk::sim
