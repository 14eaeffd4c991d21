# hmpc tune: the tuned settings of 'hqp' (docs/tuning.md).
# Made by: hmpc tune --controller hqp --robots robots/A.yaml robots/B.yaml robots/C.yaml robots/D.yaml robots/E.yaml --tasks tasks/spiral.yaml tasks/square.yaml --budget 120 --seed 1 --holdout-robots robots/P1.yaml robots/P2.yaml robots/ur5.yaml robots/panda.yaml --holdout-tasks tasks/tilted_circle.yaml tasks/zigzag.yaml --holdout-random 10
# Objective -6.59333 (start -4.41109) over 10 cases, 121 candidates.
# Only the searched fields: every other setting stays as the base gives it.
regularisation_accel_fraction: 7.592e+04
regularisation_velocity_fraction: 6.656
error_saturation: 0.1
# hqp keeps the measured velocity (docs/plant.md, "The velocity the
# controller starts from"); the tuning in this folder was searched with it.
velocity_source: measured
