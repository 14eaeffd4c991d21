dt: 0.01
step_budget: 1.5
