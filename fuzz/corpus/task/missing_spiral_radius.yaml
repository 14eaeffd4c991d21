spiral: {pitch: 0.04, turns: 2, duration: 30}
