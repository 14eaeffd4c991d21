planner_slice_work: 0
