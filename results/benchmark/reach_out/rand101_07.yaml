# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_07 at its home:
# 0.1400 m along [0.4752, 0.1981, 0.8573] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.1829 m/rad at home, 0.04056 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.066530586816954257, 0.027732170758496502, 0.12001919730948592]}
  - {position: [0, 0, 0]}
