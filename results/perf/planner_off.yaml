# The planner off: the step without the replanning (docs/performance.md,
# "Before and after").
planner_horizon: 0
