# Safe SQP against the line-search SQP among people (thesis table 8.9,
# figures 8.6-8.7): 10 people walking against the robot at 0.5 m/s (the
# crowd of table 8.4, smaller), with config/tables/8.9.yaml (sqp.method safe
# or line_search). The robot tracks 0.5 m/s along x for 20 s.
---
name: sqp_crowd
duration: 20.0            # s
seed: 90
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: velocity
  velocity: [0.5, 0.0]    # m/s (table 8.2)
crowd:
  generator:
    persons: 10           # M
    speed: 0.5            # m/s, along -x
    area: [2.0, -4.0, 12.0, 4.0]  # m, 10 x 8 m ahead of the robot
    lateral_std: 0.2      # m/s, speeds along y ~ N(0, 0.2^2)
    radius: 0.5           # m, D_person
    seed: 90
perception:
  range: 10.0             # m (the planner's D_fov applies on top)
  position_uncertainty: -1   # -1: not given, the server's D_p is used
  velocity_uncertainty: -1
...
