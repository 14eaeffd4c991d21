# A 0.1 m square in the world x-y plane, relative to the start pose, with
# orientation changes along the way (rpy in rad, applied in world axes to the
# start orientation). Rest-to-rest at every corner; each side is timed as the
# shortest quintic within max_velocity / max_acceleration (and the default
# angular limits max_velocity / 0.1 m, max_acceleration / 0.1 m).
name: square
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.05      # m/s
max_acceleration: 0.1   # m/s^2
waypoints:
  - {position: [0.0, 0.0, 0.0]}
  - {position: [0.1, 0.0, 0.0], rpy: [0.0, 0.0, 0.3]}
  - {position: [0.1, 0.1, 0.0], rpy: [0.2, 0.0, 0.3]}
  - {position: [0.0, 0.1, 0.0], rpy: [0.2, -0.2, 0.0]}
  - {position: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
