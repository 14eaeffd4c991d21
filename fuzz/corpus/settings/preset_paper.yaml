N_h: 12
preset: paper
N_l: 8
hierarchy_mode: paper
