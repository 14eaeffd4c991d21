# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for so100 at its home:
# 0.1080 m along [0.0509, -0.7355, 0.6756] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.09326 m/rad at home, 0.01967 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.0055018286011756339, -0.079436220138560956, 0.072963119534058901]}
  - {position: [0, 0, 0]}
