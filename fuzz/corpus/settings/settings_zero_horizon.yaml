dt: 0.01
N_h: 0
