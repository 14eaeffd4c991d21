name: t
max_velocity: 0.05
max_acceleration: 0.05
phases:
  - name: a
    waypoints:
      - {position: [0.1, 0, 0]}
      - {position: [0.1, 0, 0]}
