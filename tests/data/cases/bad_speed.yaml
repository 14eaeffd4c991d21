# hmpc tune --cases: a speed of 0 (docs/errors.md F52).
training:
  - {robot: ../../../robots/E.yaml, task: ../../../tasks/square.yaml, speed: 0}
