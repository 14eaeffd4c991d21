# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for baxter_left at its home:
# 0.3480 m along [0.3618, 0.9322, 0.0135] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.2831 m/rad at home, 0.06719 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.12590027334947662, 0.32439347230023724, 0.0046900212709865257]}
  - {position: [0, 0, 0]}
