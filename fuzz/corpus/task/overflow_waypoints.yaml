max_velocity: 1e-300
max_acceleration: 1e-300
waypoints:
  - {position: [0, 0, 0]}
  - {position: [1e300, 0, 0]}
