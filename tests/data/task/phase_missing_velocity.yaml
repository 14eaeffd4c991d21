name: t
max_acceleration: 0.05
phases:
  - {name: a, target: {position: [0.1, 0, 0]}}
