# a comment first
planner_start: measured
