# Two rooms joined by a 1.8 m doorway at x = 4 (config/maps/doorway.yaml):
# the robot walks from room 1 through the door while 2 people walk the other
# way through the same door, others cross or stand. (Inattentive people walk
# through walls: the simulated crowd knows no map, assumption 6.) Walls are hard constraints in every strategy;
# people are handled by the strategy.
---
name: doorway_crowd
duration: 30.0            # s
seed: 3
map: doorway
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: position
  position: [8.0, 0.0]    # m, in room 2
  max_speed: 0.5
crowd:
  people:                 # explicit: position [m], velocity [m/s], radius [m]
    - {id: 1, position: [6.5,  0.3], velocity: [-0.35,  0.0], radius: 0.3}   # heading for the door
    - {id: 2, position: [9.0, -0.8], velocity: [-0.4,  0.06], radius: 0.3}   # idem, later
    - {id: 3, position: [5.5, -2.0], velocity: [ 0.0,  0.25], radius: 0.3}   # crossing room 2
    - {id: 4, position: [8.5,  1.0], velocity: [ 0.0,  0.0], radius: 0.3}    # standing near the cabinet
    - {id: 5, position: [1.0,  2.4], velocity: [ 0.1, -0.25], radius: 0.3}   # crossing room 1
    - {id: 6, position: [2.5, -2.4], velocity: [ 0.0,  0.0], radius: 0.3}    # standing in room 1
perception:
  range: 10.0
  position_uncertainty: -1
  velocity_uncertainty: -1
...
