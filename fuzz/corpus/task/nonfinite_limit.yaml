max_velocity: 0.05
max_acceleration: .inf
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.1, 0, 0]}
