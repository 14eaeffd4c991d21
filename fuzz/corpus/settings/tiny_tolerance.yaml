position_tolerance: 1e-300
orientation_tolerance: 1e-300
