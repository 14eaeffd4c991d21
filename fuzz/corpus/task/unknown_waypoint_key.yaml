max_velocity: 0.05
max_acceleration: 0.1
waypoints:
  - {position: [0, 0, 0]}
  - {positon: [0.1, 0, 0]}
