# Walk to a point 5 m ahead and stop there (position goal). The goal is
# reached when the CoM is within goal.position_tolerance (config) and at rest.
---
name: goal_5m
duration: 25.0          # s: time to get there at <= 0.5 m/s and to stop
seed: 1
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: position
  position: [5.0, 0.0]  # m
  max_speed: 0.5        # m/s
...
