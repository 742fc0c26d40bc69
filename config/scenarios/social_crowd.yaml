# 16 people walking against the robot at 0.5 m/s as in crowd.yaml, but they
# behave like people (docs/crowds.md): the social force model, about one in
# three walking units a pair or a triple side by side, one unit in ten
# standing still. The planner still predicts everybody at constant velocity.
---
name: social_crowd
duration: 20.0            # s
seed: 7
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: velocity
  velocity: [0.5, 0.0]    # m/s
crowd:
  model: social_force     # inattentive | social_force | orca
  social_force:
    relaxation_time: 0.5  # s, tau (Helbing, Farkas & Vicsek 2000)
    anisotropy: 0.12      # lambda, weight of what is behind
  generator:
    persons: 16           # M
    speed: 0.5            # m/s, along -x: everybody's desired velocity
    area: [2.0, -4.0, 12.0, 4.0]  # m, 10 x 8 m ahead of the robot
    lateral_std: 0.2      # m/s
    radius: 0.5           # m, D_person
    seed: 7
    group_sizes: [6, 2, 1]   # weights of units of 1, 2 and 3 people
    group_spacing: 1.2    # m between neighbours of a group
    standing_fraction: 0.1   # share of units standing still
perception:
  range: 10.0             # m (the planner's D_fov applies on top)
  position_uncertainty: -1   # -1: not given, the server's D_p is used
  velocity_uncertainty: -1
...
