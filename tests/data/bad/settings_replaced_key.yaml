refine_priority: false
