planner_mode: threaded
