# Around the base of morphology A (robots/A.yaml): the end effector, from
# its home position at 0.555 m from the base axis and 0.127 m height, goes
# 2.9 rad around the base axis and back, on chords of that circle. A's
# yaw joint has to turn past its 2.75 rad limit to follow: a task that
# drives a joint to its position limit (the path is lost there by design).
name: around_base_A
frame: start
priorities: {high: [x, y, z], low: []}
max_velocity: 0.3       # m/s
max_acceleration: 0.3   # m/s^2
waypoints:
  - {position: [0.0, 0.0, 0.0]}
  - {position: [-0.2736, 0.3350, 0.0]}
  - {position: [-0.7045, 0.3722, 0.0]}
  - {position: [-1.0314, 0.0890, 0.0]}
  - {position: [-1.0878, -0.1799, 0.0]}
  - {position: [-1.0314, 0.0890, 0.0]}
  - {position: [-0.7045, 0.3722, 0.0]}
  - {position: [-0.2736, 0.3350, 0.0]}
  - {position: [0.0, 0.0, 0.0]}
