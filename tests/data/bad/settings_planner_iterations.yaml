planner_iterations: 0
