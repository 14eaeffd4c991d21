# Morphology D, 6 DoF: the lab's (yaw - elbow) x 3 arm with its homing
# configuration (../shared/reference/modules.md).
name: morphology_D
modules: [yaw, elbow, yaw, elbow, yaw, elbow, {end_effector: 0.189}]
home: [0, 0.5, 0, 1.0, 0, 1.5]
limits: {position: 2.75, velocity: 2.0, acceleration: 0.5}
