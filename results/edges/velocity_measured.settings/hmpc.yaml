# hmpc tune: the tuned settings of 'hmpc' (docs/tuning.md).
# Made by: hmpc tune --controller hmpc --cases results/tune/cases.yaml --plant mujoco --servo module --noise-q 1e-05 --noise-v 0.0001 --model-error 0.1 --run-seeds 1 2 --budget 64 --seed 1 --settings results/tune/hmpc/start.yaml
# Objective 3203.72 (start 5196.74) over 118 cases, 65 candidates.
# Only the searched fields: every other setting stays as the base gives it.
regularisation_accel_fraction: 0.3
regularisation_velocity_fraction: 0.03
error_saturation: 9.609
regularisation_jerk_time: 0.00407
planner_weight: 148.8
# and, over the tuned file: the prediction starts from the measured velocity
velocity_source: measured
