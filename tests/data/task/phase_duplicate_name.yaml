name: t
max_velocity: 0.05
max_acceleration: 0.05
phases:
  - {name: a, target: {position: [0.1, 0, 0]}}
  - {name: a, target: {position: [0.2, 0, 0]}}
