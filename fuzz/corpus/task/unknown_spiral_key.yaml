spiral: {raduis: 0.08, pitch: 0.04, turns: 2, duration: 30}
