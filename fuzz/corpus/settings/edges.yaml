position_tolerance: 1e-6
orientation_tolerance: 1e-6
terminal_weight: 1e6
velocity_weight: 1e6
planner_weight: 1e6
regularisation_accel_fraction: 0.001
regularisation_velocity_fraction: 1e6
