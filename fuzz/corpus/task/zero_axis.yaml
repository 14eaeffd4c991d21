spiral: {radius: 0.08, pitch: 0.04, turns: 2, axis: [0, 0, 0], duration: 30}
