phases:
  - {name: approach}
