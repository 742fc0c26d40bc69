# Safe SQP against the line-search SQP, alone (thesis table 8.9, figures
# 8.4-8.5): a 20 s walk at 0.5 m/s along x with nobody around, with
# config/tables/8.9.yaml (sqp.method safe or line_search).
---
name: sqp_walk
duration: 20.0          # s
seed: 89
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: velocity
  velocity: [0.5, 0.0]  # m/s (table 8.2)
...
