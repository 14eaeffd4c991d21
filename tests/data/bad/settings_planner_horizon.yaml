planner_horizon: 61
