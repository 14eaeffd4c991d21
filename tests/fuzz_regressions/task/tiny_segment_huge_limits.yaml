max_velocity: 1e308
max_acceleration: 1e308
waypoints:
  - {position: [0, 0, 0]}
  - {position: [1e-300, 0, 0]}
