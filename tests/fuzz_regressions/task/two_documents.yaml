spiral: {radius: 0.05, pitch: 0, turns: 1, duration: 5}
---
{}
