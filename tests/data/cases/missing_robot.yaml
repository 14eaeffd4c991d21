# hmpc tune --cases: a robot file that does not exist (docs/errors.md F53).
training:
  - {robot: nope.yaml, task: ../../../tasks/square.yaml}
