planner_horizon: 0.05
