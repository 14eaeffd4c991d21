priorities: {high: [x, y, z, rz]}
spiral: {radius: 0.05, pitch: -0.02, turns: 0.5, axis: [1, 1, 0], duration: 10}
