max_velocity: 0.05
max_acceleration: 0.1
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.1, 0, 0]}
spiral: {radius: 0.08, pitch: 0.04, turns: 2, duration: 30}
