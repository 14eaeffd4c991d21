spiral: {radius: 1e-300, pitch: 1e-300, turns: 1e-300, duration: 1e-300}
