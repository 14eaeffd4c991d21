priority_mode: strict
