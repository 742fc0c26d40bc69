# A 20 s walk on free ground at 0.3 m/s along x (no crowd, no map).
# Format: sim/include/safewalk/sim/scenario.hpp. Units SI.
---
name: demo
duration: 20.0          # s
seed: 1
robot:                  # the standing start: left foot down, CoM at rest inside it
  com: [0.0, 0.0]       # m
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: velocity
  velocity: [0.3, 0.0]  # m/s, world frame
perception:
  range: 10.0           # m
...
