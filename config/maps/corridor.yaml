# Corridor with pillars (safewalk map description; format: docs/obstacles.md).
# Built by safewalk-mapgen into <build>/maps/corridor.bt (target safewalk_maps).
#
# Frame: x along the corridor, y to the left, z up; the floor's top is z = 0.
# The robot starts at x = 0, y = 0 facing +x and walks to about x = 12.
# Inner width 3.4 m (walls' inner faces at y = -1.7 and y = +1.7).
# Body of the robot: cylinder of radius 0.5 m, so its centre needs 1.0 m of
# free width; the free width along the walking line is >= 1.6 m everywhere:
#   - pillar pairs at x = 3 and x = 9, y = +-1.0, radius 0.2: 1.6 m between them;
#   - a single pillar at x = 6, y = -0.55, radius 0.2: 2.05 m free on its left
#     (y from -0.35 to 1.7), so the robot has to sidestep to y >= 0.15.
# Walls 2.0 m high (above the body's 1.5 m), 0.2 m thick.
---
name: corridor
resolution: 0.05          # m, leaf voxel size
bounds:                   # m; voxels outside are dropped
  min: [-2.0, -2.5, -0.05]
  max: [15.0, 2.5, 2.5]
floor: {thickness: 0.05}  # slab z in [-0.05, 0]; never an obstacle of the body
obstacles:
  - {type: wall, name: left,  from: [-1.5,  1.8], to: [14.2,  1.8], thickness: 0.2, height: 2.0}
  - {type: wall, name: right, from: [-1.5, -1.8], to: [14.2, -1.8], thickness: 0.2, height: 2.0}
  - {type: wall, name: start end, from: [-1.6, -1.9], to: [-1.6, 1.9], thickness: 0.2, height: 2.0}
  - {type: wall, name: far end,   from: [14.1, -1.9], to: [14.1, 1.9], thickness: 0.2, height: 2.0}
  - {type: pillar, name: p1 left,  center: [3.0,  1.0], radius: 0.2, height: 2.0}
  - {type: pillar, name: p1 right, center: [3.0, -1.0], radius: 0.2, height: 2.0}
  - {type: pillar, name: p2,       center: [6.0, -0.55], radius: 0.2, height: 2.0}
  - {type: pillar, name: p3 left,  center: [9.0,  1.0], radius: 0.2, height: 2.0}
  - {type: pillar, name: p3 right, center: [9.0, -1.0], radius: 0.2, height: 2.0}
...
