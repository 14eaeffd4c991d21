regularisation_accel_fraction: 1e-300
