# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_01 at its home:
# 0.0860 m along [-0.3632, -0.0891, 0.9275] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.1426 m/rad at home, 0.03232 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [-0.031231510919604896, -0.0076658981663703385, 0.079761060242335285]}
  - {position: [0, 0, 0]}
