# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for ur3 at its home:
# 0.2400 m along [-0.9293, -0.3693, -0.0049] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.1821 m/rad at home, 0.0441 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [-0.22303289968510587, -0.088628259255278549, -0.0011650405283237443]}
  - {position: [0, 0, 0]}
