# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_00 at its home:
# 0.4500 m along [0.3659, -0.5926, -0.7176] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.347 m/rad at home, 0.1888 at the far point (fraction 0.25);
# stopped by: distance.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.16465345009560106, -0.26667937658145219, -0.3229107484704456]}
  - {position: [0, 0, 0]}
