qp_max_iterations: -3
