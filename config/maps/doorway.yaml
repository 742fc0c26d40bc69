# Two rooms joined by a doorway (safewalk map description; docs/obstacles.md).
# Built by safewalk-mapgen into <build>/maps/doorway.bt (target safewalk_maps).
#
# Frame: x forward, y to the left, z up; the floor's top is z = 0.
# Room 1: x in [-2, 4], room 2: x in [4, 10], both y in [-3, 3] (inner faces).
# The robot starts in room 1 near the origin facing +x; the doorway, 1.8 m
# wide (y in [-0.9, 0.9]), is in the dividing wall at x = 4, on its way.
# With a body radius of 0.5 m the robot's centre has 0.8 m of lateral room in
# the door. A box (a cabinet) stands in room 2 out of the straight line.
---
name: doorway
resolution: 0.05
bounds:
  min: [-3.0, -4.0, -0.05]
  max: [11.0, 4.0, 2.5]
floor: {thickness: 0.05}
obstacles:
  - {type: wall, name: north, from: [-2.1,  3.1], to: [10.1,  3.1], thickness: 0.2, height: 2.2}
  - {type: wall, name: south, from: [-2.1, -3.1], to: [10.1, -3.1], thickness: 0.2, height: 2.2}
  - {type: wall, name: west,  from: [-2.1, -3.2], to: [-2.1,  3.2], thickness: 0.2, height: 2.2}
  - {type: wall, name: east,  from: [10.1, -3.2], to: [10.1,  3.2], thickness: 0.2, height: 2.2}
  - type: doorway
    name: dividing wall
    from: [4.0, -3.0]
    to: [4.0, 3.0]
    thickness: 0.2
    height: 2.2
    gap_center: [4.0, 0.0]   # on the wall
    gap_width: 1.8           # m
  - {type: box, name: cabinet, min: [7.0, 1.6, 0.0], max: [8.0, 2.6, 1.2]}
...
