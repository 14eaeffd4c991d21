# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for panda at its home:
# 0.4460 m along [0.7665, -0.0000, 0.6423] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.2555 m/rad at home, 0.06035 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.34184788322903836, -2.6362713845838566e-16, 0.28645422798734482]}
  - {position: [0, 0, 0]}
