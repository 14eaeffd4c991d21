training:
  - {robot: "\0\x01", task: "b\"c", speed: .inf}
