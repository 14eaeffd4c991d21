planner_margin_weight: -1
