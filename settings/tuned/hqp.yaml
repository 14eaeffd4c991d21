# hmpc tune: the tuned settings of 'hqp' (docs/tuning.md).
# Made by: hmpc tune --controller hqp --cases results/tune/cases.yaml --plant mujoco --servo module --noise-q 1e-05 --noise-v 0.0001 --model-error 0.1 --run-seeds 1 2 --budget 64 --seed 1 --settings results/tune/hqp/start.yaml
# Objective 4203.92 (start 4496.58) over 118 cases, 65 candidates.
# The searched fields (the file as hmpc tune wrote it, the last line added):
regularisation_accel_fraction: 6331
regularisation_velocity_fraction: 10.32
error_saturation: 0.01035
planner_weight: 1191
# Not searched, as the base set them (the base: results/tune/hqp/start.yaml;
# hqp keeps the measured velocity: docs/plant.md, "The velocity the
# controller starts from"):
velocity_source: measured
