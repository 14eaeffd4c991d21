# hmpc tune: the tuned settings of 'hmpc' (docs/tuning.md).
# Made by: hmpc tune --controller hmpc --robots robots/A.yaml robots/B.yaml robots/C.yaml robots/D.yaml robots/E.yaml --tasks tasks/spiral.yaml tasks/square.yaml --budget 120 --seed 1 --holdout-robots robots/P1.yaml robots/P2.yaml robots/ur5.yaml robots/panda.yaml --holdout-tasks tasks/tilted_circle.yaml tasks/zigzag.yaml --holdout-random 10
# Objective -5.76959 (start -5.73319) over 10 cases, 121 candidates.
# Only the searched fields: every other setting stays as the base gives it.
regularisation_accel_fraction: 25.3
regularisation_velocity_fraction: 0.3064
error_saturation: 19.94
regularisation_jerk_time: 0.002096
