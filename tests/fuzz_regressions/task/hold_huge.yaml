max_velocity: 0.05
max_acceleration: 0.1
phases:
  - {name: wait, hold: 1e300}
