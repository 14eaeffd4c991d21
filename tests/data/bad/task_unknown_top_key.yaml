name: t
prioritys: {high: [x, y, z], low: [rx, ry, rz]}
spiral: {radius: 0.08, pitch: 0.04, turns: 2, axis: [0, 0, 1], duration: 30}
