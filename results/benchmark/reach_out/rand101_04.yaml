# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_04 at its home:
# 0.3260 m along [-0.9590, 0.2151, -0.1844] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.3959 m/rad at home, 0.09723 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [-0.31264642714691232, 0.07010733470287471, -0.060109676534893804]}
  - {position: [0, 0, 0]}
