# Morphology B, 5 DoF: the lab's example arm, elbow - yaw - elbow - yaw - elbow,
# end effector 0.189 m (../shared/reference/modules.md).
name: morphology_B
modules: [elbow, yaw, elbow, yaw, elbow, {end_effector: 0.189}]
home: [-0.25, -0.25, -1.5, 0.25, 1.5]
limits: {position: 2.75, velocity: 2.0, acceleration: 0.5}
