priorities: {high: [x, y, z, rz], low: [rx, ry, rz]}
spiral: {radius: 0.08, pitch: 0.04, turns: 2, duration: 30}
