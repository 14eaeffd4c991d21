{dt: 0.005, N_h: 20, N_l: 5, priority_mode: equality}
