# Walk down a 14 m corridor between pillars (config/maps/corridor.yaml) to a
# goal at the far end, and stop there (a goal_reached event). No crowd.
---
name: corridor
duration: 45.0            # s: 12 m at <= 0.5 m/s, a sidestep, and the stop
seed: 1
map: corridor             # built from config/maps/corridor.yaml into <build>/maps/corridor.bt
robot:
  com: [0.0, 0.0]
  support: {x: 0.0, y: 0.05, theta: 0.0, side: left}
goal:
  mode: position
  position: [12.0, 0.0]   # m, near the far wall (x = 14)
  max_speed: 0.5          # m/s
...
