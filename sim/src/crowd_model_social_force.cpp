// The social force model: Helbing & Molnár 1995, with the circular repulsion
// and body forces of Helbing, Farkas & Vicsek 2000, the anisotropy
// w(phi) = lambda + (1 - lambda)(1 + cos phi)/2, and the attraction to the
// group's centre of Moussaïd et al. 2010.
//
//   dv_i/dt = (v0_i - v_i) / tau_i + sum_j f_ij + f_i,robot + f_iW + f_i,group
//
// integrated over fixed sub-steps h: the driving term exactly (the other
// forces held over the sub-step), v_i <- v0 + (v_i - v0) e^{-h/tau}
// + tau (1 - e^{-h/tau}) f, then |v_i| capped at v_max and x_i <- x_i + h v_i.
#include "safewalk/sim/crowd_models.hpp"

#include "crowd_model_parts.hpp"

#include <algorithm>
#include <cmath>

namespace safewalk::sim {

namespace social_force {

double anisotropy_weight(double lambda, const Vec2& heading, const Vec2& normal) {
  if (heading.squaredNorm() == 0.0) return 1.0;  // no direction of motion: felt from everywhere alike
  const double cos_phi = -heading.dot(normal);
  return lambda + (1.0 - lambda) * 0.5 * (1.0 + cos_phi);
}

Vec2 pair_force(const SocialForceParams& p, const Vec2& xi, const Vec2& vi, double ri, const Vec2& heading,
                const Vec2& xj, const Vec2& vj, double rj) {
  const Vec2 diff = xi - xj;
  const double d = diff.norm();
  if (d == 0.0) return Vec2::Zero();  // no direction: the discs coincide (never in practice)
  const Vec2 n = diff / d;
  const double r = ri + rj;
  const double overlap = std::max(r - d, 0.0);
  const Vec2 t(-n.y(), n.x());
  Vec2 f = p.strength * std::exp((r - d) / p.range) * anisotropy_weight(p.anisotropy, heading, n) * n;
  f += p.body_stiffness * overlap * n + p.friction * overlap * (vj - vi).dot(t) * t;
  return f;
}

Vec2 wall_force(const SocialForceParams& p, const Vec2& xi, const Vec2& vi, double ri, const Vec2& q, bool inside) {
  const Vec2 diff = inside ? Vec2(q - xi) : Vec2(xi - q);
  const double norm = diff.norm();
  if (norm == 0.0) return Vec2::Zero();
  const Vec2 n = diff / norm;
  const double d = inside ? -norm : norm;  // signed distance of the axis to the wall
  const double overlap = std::max(ri - d, 0.0);
  const Vec2 t(-n.y(), n.x());
  return p.wall_strength * std::exp((ri - d) / p.wall_range) * n + p.body_stiffness * overlap * n -
         p.friction * overlap * vi.dot(t) * t;
}

}  // namespace social_force

namespace detail {

namespace {

class SocialForceCrowd final : public AgentCrowd {
 public:
  SocialForceCrowd(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
                   const std::shared_ptr<const obstacles::ObstacleMap>& map)
      : AgentCrowd(params, std::move(agents), map, params.social_force.wall_cutoff) {
    // Members of each group, in the people's order.
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      if (agents_[i].group == 0) continue;
      auto it = std::find_if(groups_.begin(), groups_.end(),
                             [&](const Group& g) { return g.number == agents_[i].group; });
      if (it == groups_.end()) it = groups_.insert(groups_.end(), Group{agents_[i].group, {}});
      it->members.push_back(i);
    }
  }

  void step(std::vector<Person>& people, const RobotDisc& robot, double dt) override {
    check_people(people, "social force");
    const SocialForceParams& p = params_.social_force;
    const int n = substeps(dt, p.substep);
    const double h = dt / n;
    const double decay = std::exp(-h / p.relaxation_time);
    forces_.assign(people.size(), Vec2::Zero());
    for (int s = 0; s < n; ++s) {
      const Vec2 robot_position = robot_at(robot, s * h);
      for (std::size_t i = 0; i < people.size(); ++i) forces_[i] = interaction(people, i, robot, robot_position);
      for (std::size_t i = 0; i < people.size(); ++i) {
        Person& person = people[i];
        const Vec2& v0 = agents_[i].desired_velocity;
        Vec2 v = v0 + (person.velocity - v0) * decay + p.relaxation_time * (1.0 - decay) * forces_[i];
        const double speed = v.norm();
        if (speed > v_max_[i]) v *= v_max_[i] / speed;
        person.velocity = v;
        person.position += h * v;
      }
    }
  }

 private:
  struct Group {
    std::uint32_t number;
    std::vector<std::size_t> members;
  };

  // Every force on person i but the driving one.
  Vec2 interaction(const std::vector<Person>& people, std::size_t i, const RobotDisc& robot,
                   const Vec2& robot_position) const {
    const SocialForceParams& p = params_.social_force;
    const Person& me = people[i];
    const Vec2 heading = heading_of(i, me);
    Vec2 f = Vec2::Zero();
    for (std::size_t j = 0; j < people.size(); ++j)
      if (j != i)
        f += social_force::pair_force(p, me.position, me.velocity, me.radius, heading, people[j].position,
                                      people[j].velocity, people[j].radius);
    f += social_force::pair_force(p, me.position, me.velocity, me.radius, heading, robot_position, robot.velocity,
                                  robot.radius);
    if (const auto wall = walls_.nearest(me.position))
      f += social_force::wall_force(p, me.position, me.velocity, me.radius, wall->point, wall->inside);
    if (agents_[i].group != 0) f += group_pull(people, i);
    return f;
  }

  // Direction of motion: the velocity, else the desired one, else none.
  Vec2 heading_of(std::size_t i, const Person& me) const {
    if (me.velocity.squaredNorm() > 0.0) return me.velocity.normalized();
    if (agents_[i].desired_velocity.squaredNorm() > 0.0) return agents_[i].desired_velocity.normalized();
    return Vec2::Zero();
  }

  // Moussaïd et al. 2010: beta_2 U_i towards the group's centre of mass when
  // farther than the threshold.
  Vec2 group_pull(const std::vector<Person>& people, std::size_t i) const {
    const SocialForceParams& p = params_.social_force;
    for (const Group& g : groups_) {
      if (g.number != agents_[i].group) continue;
      if (g.members.size() < 2) return Vec2::Zero();
      Vec2 centre = Vec2::Zero();
      for (std::size_t m : g.members) centre += people[m].position;
      centre /= static_cast<double>(g.members.size());
      const Vec2 to_centre = centre - people[i].position;
      const double threshold = static_cast<double>(g.members.size() - 1) * p.group_threshold;
      const double d = to_centre.norm();
      return d > threshold ? Vec2(p.group_attraction * to_centre / d) : Vec2::Zero();
    }
    return Vec2::Zero();
  }

  std::vector<Group> groups_;
  std::vector<Vec2> forces_;  // per person, reused
};

}  // namespace

std::unique_ptr<CrowdModel> make_social_force(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
                                              const std::shared_ptr<const obstacles::ObstacleMap>& map) {
  return std::make_unique<SocialForceCrowd>(params, std::move(agents), map);
}

}  // namespace detail

}  // namespace safewalk::sim
