# A held-out task of the tuning procedure (docs/tuning.md): a zigzag in the
# world x-z plane, relative to the start pose, with orientation changes at
# the corners (rpy in rad, world axes, applied to the start orientation).
# Rest to rest at every corner, each side the shortest quintic within the
# limits below. Position is the high priority, orientation the low one.
name: zigzag
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.08      # m/s
max_acceleration: 0.2   # m/s^2
waypoints:
  - {position: [0.0, 0.0, 0.0]}
  - {position: [0.05, 0.0, 0.05], rpy: [0.1, 0.0, 0.0]}
  - {position: [0.1, 0.0, -0.03], rpy: [0.1, 0.15, 0.0]}
  - {position: [0.15, 0.0, 0.05], rpy: [0.0, 0.15, -0.2]}
  - {position: [0.05, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
