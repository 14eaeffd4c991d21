refine_priority: maybe
