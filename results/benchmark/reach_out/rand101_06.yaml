# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for rand101_06 at its home:
# 0.4500 m along [0.6173, -0.4088, 0.6722] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.3683 m/rad at home, 0.2289 at the far point (fraction 0.25);
# stopped by: distance.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.27777951459679795, -0.18397275070505564, 0.30247738472220165]}
  - {position: [0, 0, 0]}
