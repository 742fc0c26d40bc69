# Adapting the step rotation (thesis table 8.8, figure 8.3): 20 people
# walking against the robot at 0.5 m/s, spreading sideways; with
# config/tables/8.8.yaml the robot may turn its feet to face where it walks.
# It tracks 0.5 m/s along x for 20 s, or until a failure.
---
name: turning_crowd
duration: 20.0            # s
seed: 88
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: velocity
  velocity: [0.5, 0.0]    # m/s (table 8.2)
crowd:
  generator:
    persons: 20           # M
    speed: 0.5            # m/s, along -x
    area: [2.0, -4.0, 12.0, 4.0]  # m, 10 x 8 m ahead of the robot
    lateral_std: 0.5      # m/s, speeds along y ~ N(0, 0.5^2)
    radius: 0.5           # m, D_person
    seed: 88
perception:
  range: 10.0             # m (the planner's D_fov applies on top)
  position_uncertainty: -1   # -1: not given, the server's D_p is used
  velocity_uncertainty: -1
...
