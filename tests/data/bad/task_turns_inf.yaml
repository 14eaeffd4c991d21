spiral: {radius: 0.08, pitch: 0.04, turns: .inf, axis: [0, 0, 1], duration: 30}
