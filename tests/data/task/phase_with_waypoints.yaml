name: t
max_velocity: 0.05
max_acceleration: 0.05
waypoints: [{position: [0, 0, 0]}, {position: [0.1, 0, 0]}]
phases:
  - {name: a, target: {position: [0.1, 0, 0]}}
