# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_02 at its home:
# 0.4500 m along [-0.5801, 0.3601, 0.7306] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.5574 m/rad at home, 0.2774 at the far point (fraction 0.25);
# stopped by: distance.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [-0.26106532219706985, 0.16203238715825077, 0.32877104960433917]}
  - {position: [0, 0, 0]}
