# A held-out task of the benchmark (docs/benchmark.md, "Tasks"): a step in
# the reference. At t = 0 the reference is already 5 mm along world x and
# 5 mm along world z from the start pose (7.1 mm, inside the 1 cm
# completion tolerance) and turned 0.05 rad about world x: its first
# waypoint is not the start pose, which is how a task file states a step
# (docs/tasks.md, "Anchoring"). From there a 0.1 m line along world y and
# back, rest to rest. Position is the high priority, orientation the low one.
name: step
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.05      # m/s
max_acceleration: 0.1   # m/s^2
waypoints:
  - {position: [0.005, 0.0, 0.005], rpy: [0.05, 0.0, 0.0]}
  - {position: [0.005, 0.1, 0.005]}
  - {position: [0.005, 0.0, 0.005]}
