planner_secondary_weight: 2
