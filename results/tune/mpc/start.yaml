# hmpc tune: the tuned settings of 'mpc' (docs/tuning.md).
# Made by: hmpc tune --controller mpc --robots robots/A.yaml robots/B.yaml robots/C.yaml robots/D.yaml robots/E.yaml --tasks tasks/spiral.yaml tasks/square.yaml --budget 120 --seed 1 --holdout-robots robots/P1.yaml robots/P2.yaml robots/ur5.yaml robots/panda.yaml --holdout-tasks tasks/tilted_circle.yaml tasks/zigzag.yaml --holdout-random 10
# Objective -6.14656 (start -4.65253) over 10 cases, 121 candidates.
# Only the searched fields: every other setting stays as the base gives it.
regularisation_accel_fraction: 255.8
regularisation_velocity_fraction: 11.67
error_saturation: 0.1
regularisation_jerk_time: 1.427e-05
mpc_secondary_ratio: 1.488e-05
