# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_05 at its home:
# 0.2400 m along [-0.0000, -1.0000, -0.0000] (line 4: -y) and back;
# sigma_min(J_pos) 0.3324 m/rad at home, 0.08181 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [-0, -0.23999999999999999, -0]}
  - {position: [0, 0, 0]}
