# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_08 at its home:
# 0.1820 m along [-0.4630, 0.0592, 0.8844] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.216 m/rad at home, 0.05111 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [-0.084258797421546405, 0.01076617493732175, 0.16096131378158476]}
  - {position: [0, 0, 0]}
