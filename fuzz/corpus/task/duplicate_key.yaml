max_velocity: 0.05
max_acceleration: 0.1
max_velocity: 0.2
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.1, 0, 0]}
