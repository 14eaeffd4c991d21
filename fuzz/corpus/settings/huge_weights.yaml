velocity_weight: 1e308
terminal_weight: 1e308
