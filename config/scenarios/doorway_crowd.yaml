# Two rooms joined by a 1.8 m doorway at x = 4 (config/maps/doorway.yaml):
# the robot walks from room 1 through the door while 6 people walk the other
# way through the same door. Walls are hard constraints in every strategy;
# people are handled by the strategy.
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
    - {id: 1, position: [7.0,  0.3], velocity: [-0.4,  0.0], radius: 0.3}
    - {id: 2, position: [9.0, -0.5], velocity: [-0.5,  0.05], radius: 0.3}
    - {id: 3, position: [11.0, 1.0], velocity: [-0.5, -0.1], radius: 0.3}
    - {id: 4, position: [6.5, -2.0], velocity: [ 0.0,  0.3], radius: 0.3}
    - {id: 5, position: [1.5,  2.5], velocity: [ 0.1, -0.3], radius: 0.3}
    - {id: 6, position: [12.0, -1.0], velocity: [-0.6, 0.1], radius: 0.3}
perception:
  range: 10.0
  position_uncertainty: -1
  velocity_uncertainty: -1
