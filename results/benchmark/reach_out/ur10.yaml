# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for ur10 at its home:
# 0.3120 m along [0.3558, 0.8884, 0.2901] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.3215 m/rad at home, 0.07802 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.11100439573130803, 0.27718031347056138, 0.09051573317765528]}
  - {position: [0, 0, 0]}
