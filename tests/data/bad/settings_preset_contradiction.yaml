preset: paper
error_saturation: 3
