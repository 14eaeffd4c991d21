planner_horizon: 3
planner_dt: 0.001
