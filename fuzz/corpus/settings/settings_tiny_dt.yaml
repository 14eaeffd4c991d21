dt: 1e-9
