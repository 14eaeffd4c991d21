N_h: ten
