# A world-frame task with a rotation-only segment, default priorities, and
# explicit angular limits.
name: turn
frame: world
max_velocity: 0.05
max_acceleration: 0.1
max_angular_velocity: 0.4
max_angular_acceleration: 0.8
waypoints:
  - {position: [0.3, 0.0, 0.5]}
  - {position: [0.3, 0.0, 0.5], rpy: [0.0, 0.0, 1.0]}
  - {position: [0.3, 0.1, 0.5]}
