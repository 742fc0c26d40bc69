# Walk to a point 8 m ahead and stop there while six people cross the robot's
# path or walk towards it, one at a time: the planner slows down, lets them
# pass or steps aside, and reaches the goal (the default scenario of
# scripts/demo). Explicit people: position [m], velocity [m/s], radius [m].
---
name: crossing
duration: 30.0            # s: 8 m at <= 0.5 m/s, the waits, and the stop
seed: 1
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: position
  position: [8.0, 0.0]    # m
  max_speed: 0.5          # m/s
crowd:
  people:
    - {id: 1, position: [2.5, -3.0], velocity: [ 0.0,  0.5], radius: 0.3}   # crossing from the right
    - {id: 2, position: [4.0,  4.5], velocity: [ 0.0, -0.5], radius: 0.3}   # crossing from the left, later
    - {id: 3, position: [11.0, 0.8], velocity: [-0.4,  0.0], radius: 0.3}   # walking towards the robot, offset
    - {id: 4, position: [6.0, -6.0], velocity: [ 0.05, 0.5], radius: 0.3}  # crossing from the right, late
    - {id: 5, position: [9.5,  2.5], velocity: [ 0.0,  0.0], radius: 0.3}   # standing beside the goal
    - {id: 6, position: [1.0,  3.0], velocity: [ 0.3,  0.0], radius: 0.3}   # walking alongside, at the left
perception:
  range: 10.0
  position_uncertainty: -1
  velocity_uncertainty: -1
...
