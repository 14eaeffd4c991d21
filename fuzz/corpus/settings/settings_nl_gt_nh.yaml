N_h: 5
N_l: 10
