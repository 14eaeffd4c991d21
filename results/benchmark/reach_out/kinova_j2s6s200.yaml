# The benchmark's task near a singular configuration (docs/benchmark.md,
# "Tasks"), made by `hmpc robots --reach-out` for kinova_j2s6s200 at its home:
# 0.1880 m along [0.0467, 0.2973, 0.9536] (line 0: away from the first joint) and back;
# sigma_min(J_pos) 0.177 m/rad at home, 0.0437 at the far point (fraction 0.25);
# stopped by: sigma.
name: reach_out
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
max_velocity: 0.10000000000000001
max_acceleration: 0.20000000000000001
waypoints:
  - {position: [0, 0, 0]}
  - {position: [0.0087754487426135522, 0.055900841561844578, 0.17928214471063009]}
  - {position: [0, 0, 0]}
