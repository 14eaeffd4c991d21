# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for tiago_arm at its home:
# 0.1740 m along [0.8897, 0.1868, -0.4165] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.2172 m/rad at home, 0.05103 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.15481313044851358, 0.032508110457375741, -0.07247149367318563]}
  - {position: [0, 0, 0]}
