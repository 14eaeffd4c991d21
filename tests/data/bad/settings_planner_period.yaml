planner_horizon: 3
planner_period: 4
