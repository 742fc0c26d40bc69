# The crowd of crowd.yaml (16 people against the robot at 0.5 m/s, thesis
# table 8.4) seen through an imperfect sensor (docs/perception.md): noisy
# positions and velocities, people missed for a few periods, observations
# 0.1 s old, and people hidden behind each other. The observations carry
# the D_p, D_v meant to cover those errors.
---
name: noisy_crowd
duration: 20.0            # s
seed: 7                   # also seeds the sensor's draws (their own stream)
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: velocity
  velocity: [0.5, 0.0]    # m/s
crowd:
  generator:
    persons: 16           # M
    speed: 0.5            # m/s, along -x
    area: [2.0, -4.0, 12.0, 4.0]  # m, 10 x 8 m ahead of the robot
    lateral_std: 0.2      # m/s
    radius: 0.5           # m, D_person
    seed: 7
perception:
  range: 10.0             # m (the planner's D_fov applies on top)
  position_uncertainty: 0.15  # m, D_p sent with every observation
  velocity_uncertainty: 0.1   # m/s, D_v
  position_noise: 0.05    # m, std per axis
  velocity_noise: 0.1     # m/s, std per axis
  miss_probability: 0.05  # per person per period ...
  miss_periods: 3         # ... lost for 0.3 s
  latency: 0.1            # s: the observation is of the previous period
  occlusion: people       # hidden behind a closer person
  occlusion_rays: 5       # lines of sight across each person
  occlusion_fraction: 0.6 # hidden when 3 of 5 are blocked
...
