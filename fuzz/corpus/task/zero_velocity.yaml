max_velocity: 0
max_acceleration: 0.1
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.1, 0, 0]}
