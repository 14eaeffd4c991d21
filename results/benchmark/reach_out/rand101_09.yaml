# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_09 at its home:
# 0.4500 m along [-0.0856, 0.9570, -0.2771] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.5007 m/rad at home, 0.1953 at the far point (fraction 0.25);
# stopped by: distance.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [-0.03851053525335528, 0.43065744804417599, -0.12470405413850018]}
  - {position: [0, 0, 0]}
