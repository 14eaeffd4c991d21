planner_weight: -1
