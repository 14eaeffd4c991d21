training:
  - {robot: a, task: b, speed: 1e308}
  - {robot: a, task: b, speed: -0.0}
