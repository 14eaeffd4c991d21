# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for ur5 at its home:
# 0.3480 m along [0.8067, 0.1855, 0.5611] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.3007 m/rad at home, 0.0701 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.28071800990232409, 0.06455994201317744, 0.19527778369219026]}
  - {position: [0, 0, 0]}
