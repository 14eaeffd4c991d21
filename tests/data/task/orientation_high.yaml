# Orientation as the high priority: hmpc tune refuses it (it scores the
# position as the high priority).
name: orientation_high
frame: start
priorities: {high: [x, y, z, rz], low: [rx, ry]}
spiral: {radius: 0.05, pitch: 0.0, turns: 1, duration: 5}
