// safewalk::sim — private parts shared by the crowd models (crowd_model*.cpp).
#pragma once

#include "safewalk/obstacles/obstacle_query.hpp"
#include "safewalk/sim/crowd_models.hpp"

#include <memory>
#include <optional>
#include <vector>

namespace safewalk::sim::detail {

/// The nearest point of the map's walls to a person, within a cutoff.
class Walls {
 public:
  /// `map` may be null (never a wall). `reach`: m from the axis beyond which
  /// walls are not looked for.
  Walls(const std::shared_ptr<const obstacles::ObstacleMap>& map, double reach);

  struct Nearest {
    Vec2 point = Vec2::Zero();  ///< the wall point (inside: the exit point to free space)
    double distance = 0.0;      ///< m from the axis, >= 0
    bool inside = false;        ///< the axis is in (or on) an obstacle
  };
  /// nullopt: no map, or nothing within the reach.
  std::optional<Nearest> nearest(const Vec2& position) const;

 private:
  std::optional<obstacles::ObstacleQuery> query_;
  double reach_ = 0.0;
};

/// The robot's position `elapsed` seconds into the period.
inline Vec2 robot_at(const RobotDisc& robot, double elapsed) { return robot.position + elapsed * robot.velocity; }

/// Number of fixed sub-steps of at most `substep` in dt (at least 1).
int substeps(double dt, double substep);

/// What the steering models share: their parameters, the agents, each
/// agent's speed cap, the walls.
class AgentCrowd : public CrowdModel {
 protected:
  /// `wall_cutoff`: m from the body beyond which walls are not looked for.
  AgentCrowd(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
             const std::shared_ptr<const obstacles::ObstacleMap>& map, double wall_cutoff);
  /// Throws std::invalid_argument naming `model` when people and agents differ in number.
  void check_people(const std::vector<Person>& people, const char* model) const;

  CrowdModelParams params_;
  std::vector<CrowdAgent> agents_;
  std::vector<double> v_max_;  ///< max_speed() of each agent
  Walls walls_;
};

std::unique_ptr<CrowdModel> make_social_force(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
                                              const std::shared_ptr<const obstacles::ObstacleMap>& map);
std::unique_ptr<CrowdModel> make_orca(const CrowdModelParams& params, std::vector<CrowdAgent> agents,
                                      const std::shared_ptr<const obstacles::ObstacleMap>& map);

}  // namespace safewalk::sim::detail
