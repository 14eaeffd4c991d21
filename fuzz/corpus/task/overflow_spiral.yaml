spiral: {radius: 1e300, pitch: 0.04, turns: 1e300, duration: 30}
