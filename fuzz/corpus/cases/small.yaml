training:
  - {robot: ../robots/D.yaml, task: ../tasks/spiral.yaml, speed: 4}
heldout:
  - {robot: r.yaml, task: t.yaml}
