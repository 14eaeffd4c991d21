# 0.5 m at 1e-4 m/s (quintic: 9375 s, 937501 steps of 0.01 s, under the 10^6 per run): an
# oracle plan of it would need more memory than the oracle allows (F46).
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.5, 0, 0]}
max_velocity: 0.0001
max_acceleration: 0.1
