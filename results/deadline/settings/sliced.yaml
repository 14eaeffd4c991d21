planner_mode: sliced
