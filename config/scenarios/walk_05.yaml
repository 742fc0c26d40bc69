# A 20 s walk at the thesis's reference velocity, 0.5 m/s along x (table 8.2).
# With fixed 0.8 s steps and L = 0.30 m the robot cannot walk that fast: its
# CoM crosses its kinematic region (7.11b) in the 7 sampling intervals of a
# step, which caps the mean speed near 0.43 m/s (docs/planner.md, "The speed
# cap"): expect it to walk at that cap.
---
name: walk_05
duration: 20.0          # s
seed: 1
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: velocity
  velocity: [0.5, 0.0]  # m/s
...
