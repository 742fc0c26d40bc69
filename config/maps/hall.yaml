# Open hall, 30 x 20 m, with a few pillars (safewalk map description;
# docs/obstacles.md). Built into <build>/maps/hall.bt; also the map of
# safewalk-bench-obstacles (30 x 20 m at 0.05 m).
#
# Frame: x forward, y to the left, z up; the floor's top is z = 0.
# Outer walls' inner faces at x = 0, x = 30, y = -10, y = 10 (walls 0.2 m
# thick outside that, 2.5 m high). Pillars of radius 0.3 m in two rows at
# y = -4 and y = 4, every 6 m along x, and one square column at the centre.
# The robot starts near (2, 0) facing +x.
---
name: hall
resolution: 0.05
bounds:
  min: [-0.5, -10.5, -0.05]
  max: [30.5, 10.5, 3.0]
floor: {thickness: 0.05}
obstacles:
  - {type: wall, name: west,  from: [-0.1, -10.2], to: [-0.1, 10.2], thickness: 0.2, height: 2.5}
  - {type: wall, name: east,  from: [30.1, -10.2], to: [30.1, 10.2], thickness: 0.2, height: 2.5}
  - {type: wall, name: south, from: [-0.2, -10.1], to: [30.2, -10.1], thickness: 0.2, height: 2.5}
  - {type: wall, name: north, from: [-0.2,  10.1], to: [30.2,  10.1], thickness: 0.2, height: 2.5}
  - {type: pillar, center: [6.0, -4.0], radius: 0.3, height: 2.5}
  - {type: pillar, center: [12.0, -4.0], radius: 0.3, height: 2.5}
  - {type: pillar, center: [18.0, -4.0], radius: 0.3, height: 2.5}
  - {type: pillar, center: [24.0, -4.0], radius: 0.3, height: 2.5}
  - {type: pillar, center: [6.0, 4.0], radius: 0.3, height: 2.5}
  - {type: pillar, center: [12.0, 4.0], radius: 0.3, height: 2.5}
  - {type: pillar, center: [18.0, 4.0], radius: 0.3, height: 2.5}
  - {type: pillar, center: [24.0, 4.0], radius: 0.3, height: 2.5}
  - {type: box, name: central column, center: [15.0, 0.0, 1.25], size: [0.6, 0.6, 2.5]}
...
