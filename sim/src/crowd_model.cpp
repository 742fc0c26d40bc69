// The crowd models' common parts: names, parameters, the inattentive crowd,
// walls, the factory.
#include "safewalk/sim/crowd_models.hpp"

#include "crowd_model_parts.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace safewalk::sim {

namespace {

constexpr double kMinResponsibility = 0.5;  // below: a person would count on the robot more than on a person
constexpr double kMaxSubstep = 1.0;         // s: a sub-step longer than any control period

struct ModelName {
  CrowdModelKind kind;
  const char* name;
};
constexpr ModelName kModelNames[] = {
    {CrowdModelKind::Inattentive, "inattentive"},
    {CrowdModelKind::SocialForce, "social_force"},
    {CrowdModelKind::Orca, "orca"},
};

// Assumption 6: constant velocity, whatever the robot and the others do.
class InattentiveCrowd final : public CrowdModel {
 public:
  void step(std::vector<Person>& people, const RobotDisc&, double dt) override { move_crowd(people, dt); }
};

std::string positive(const char* key, double v) {
  return std::isfinite(v) && v > 0.0 ? std::string() : std::string(key) + " must be > 0, got " + std::to_string(v);
}
std::string non_negative(const char* key, double v) {
  return std::isfinite(v) && v >= 0.0 ? std::string() : std::string(key) + " must be >= 0, got " + std::to_string(v);
}

}  // namespace

const char* to_string(CrowdModelKind kind) {
  for (const auto& n : kModelNames)
    if (n.kind == kind) return n.name;
  return "?";
}

std::optional<CrowdModelKind> parse_crowd_model(const std::string& name) {
  for (const auto& n : kModelNames)
    if (name == n.name) return n.kind;
  return std::nullopt;
}

std::string validate(const CrowdModelParams& p) {
  const SocialForceParams& s = p.social_force;
  const OrcaParams& o = p.orca;
  for (const std::string& problem : {
           positive("max_speed_factor", p.max_speed_factor),
           non_negative("standing_max_speed", p.standing_max_speed),
           positive("social_force.relaxation_time", s.relaxation_time),
           non_negative("social_force.strength", s.strength),
           positive("social_force.range", s.range),
           non_negative("social_force.wall_strength", s.wall_strength),
           positive("social_force.wall_range", s.wall_range),
           non_negative("social_force.body_stiffness", s.body_stiffness),
           non_negative("social_force.friction", s.friction),
           non_negative("social_force.group_attraction", s.group_attraction),
           non_negative("social_force.group_threshold", s.group_threshold),
           positive("social_force.wall_cutoff", s.wall_cutoff),
           positive("social_force.substep", s.substep),
           positive("orca.time_horizon", o.time_horizon),
           positive("orca.wall_time_horizon", o.wall_time_horizon),
           positive("orca.wall_cutoff", o.wall_cutoff),
           positive("orca.substep", o.substep),
       })
    if (!problem.empty()) return problem;
  if (!(s.anisotropy >= 0.0 && s.anisotropy <= 1.0))
    return "social_force.anisotropy must be in [0, 1], got " + std::to_string(s.anisotropy);
  if (!(o.robot_responsibility >= kMinResponsibility && o.robot_responsibility <= 1.0))
    return "orca.robot_responsibility must be in [0.5, 1], got " + std::to_string(o.robot_responsibility);
  if (s.substep > kMaxSubstep) return "social_force.substep must be <= 1 s";
  if (o.substep > kMaxSubstep) return "orca.substep must be <= 1 s";
  return "";
}

std::vector<CrowdAgent> agents_of(const std::vector<Person>& people, const std::vector<std::uint32_t>& groups) {
  if (!groups.empty() && groups.size() != people.size())
    throw std::invalid_argument("crowd model: one group number per person expected");
  std::vector<CrowdAgent> agents(people.size());
  for (std::size_t i = 0; i < people.size(); ++i) {
    agents[i].desired_velocity = people[i].velocity;
    agents[i].group = groups.empty() ? 0 : groups[i];
  }
  return agents;
}

double max_speed(const CrowdModelParams& p, const CrowdAgent& agent) {
  const double desired = agent.desired_velocity.norm();
  return desired > 0.0 ? p.max_speed_factor * desired : p.standing_max_speed;
}

std::unique_ptr<CrowdModel> make_crowd_model(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
                                             std::shared_ptr<const obstacles::ObstacleMap> map) {
  if (const std::string problem = validate(params); !problem.empty())
    throw std::invalid_argument("crowd model: " + problem);
  switch (params.kind) {
    case CrowdModelKind::SocialForce:
      return detail::make_social_force(params, std::move(agents), map);
    case CrowdModelKind::Orca:
      return detail::make_orca(params, std::move(agents), map);
    case CrowdModelKind::Inattentive:
      break;
  }
  return std::make_unique<InattentiveCrowd>();
}

namespace detail {

Walls::Walls(const std::shared_ptr<const obstacles::ObstacleMap>& map, double reach) : reach_(reach) {
  if (!map) return;
  obstacles::QuerySettings settings;
  settings.radius = reach;  // distance() is the axis distance: the radius does not enter it
  settings.range = reach;
  settings.fcl_check = obstacles::FclCheck::None;
  query_.emplace(map, settings);
}

std::optional<Walls::Nearest> Walls::nearest(const Vec2& position) const {
  if (!query_) return std::nullopt;
  Vec2 point = position;
  const double d = query_->distance(position, &point);
  if (d >= reach_) return std::nullopt;
  Nearest n;
  n.point = point;
  n.distance = std::abs(d);
  n.inside = d <= 0.0;
  return n;
}

namespace {
constexpr double kWallReachRadius = 1.0;  // m: the largest body radius the wall look-up serves
}  // namespace

AgentCrowd::AgentCrowd(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
                       const std::shared_ptr<const obstacles::ObstacleMap>& map, double wall_cutoff)
    : params_(params), agents_(std::move(agents)), walls_(map, kWallReachRadius + wall_cutoff) {
  for (const auto& a : agents_) v_max_.push_back(max_speed(params_, a));
}

void AgentCrowd::check_people(const std::vector<Person>& people, const char* model) const {
  if (people.size() != agents_.size())
    throw std::invalid_argument(std::string(model) + " crowd: one agent per person expected, got " +
                                std::to_string(people.size()) + " people for " + std::to_string(agents_.size()) +
                                " agents");
}

int substeps(double dt, double substep) {
  constexpr double kRoundDown = 1e-9;  // dt = k * substep gives k, not k + 1
  return std::max(1, static_cast<int>(std::ceil(dt / substep - kRoundDown)));
}

}  // namespace detail

}  // namespace safewalk::sim
