# hmpc tune: the tuned settings of 'mpc' (docs/tuning.md).
# Made by: hmpc tune --controller mpc --cases results/tune/cases.yaml --plant mujoco --servo module --noise-q 1e-05 --noise-v 0.0001 --model-error 0.1 --run-seeds 1 2 --budget 64 --seed 1 --settings results/tune/mpc/start.yaml
# Objective 2797.18 (start 7097.55) over 118 cases, 65 candidates.
# Only the searched fields: every other setting stays as the base gives it.
regularisation_accel_fraction: 0.8522
regularisation_velocity_fraction: 0.03571
error_saturation: 100
regularisation_jerk_time: 1e-05
mpc_secondary_ratio: 0.0002747
planner_weight: 39.73
# and, over the tuned file: the prediction starts from the measured velocity
velocity_source: measured
