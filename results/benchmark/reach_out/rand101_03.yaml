# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_03 at its home:
# 0.4020 m along [0.0000, 1.0000, 0.0000] (line 3: +y) and back;
# sigma_min(J_pos) 0.4802 m/rad at home, 0.114 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0, 0.40200000000000002, 0]}
  - {position: [0, 0, 0]}
