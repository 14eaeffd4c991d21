N_hh: 10
