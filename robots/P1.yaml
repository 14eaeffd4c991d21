# P1, 5 DoF, non-redundant: the lab's module order elbow - yaw - elbow - yaw -
# elbow (as morphology B), for the pick-and-place experiment (paper section
# IV-B). Home: the gripper points straight down (ee z axis along -world z,
# within 0.003 rad), 0.40 m from the base at 0.38 m height, away from
# singularities (smallest singular value of the [x y z rx ry] Jacobian rows:
# 0.20), so a top grasp needs no large reorientation.
name: P1
modules: [elbow, yaw, elbow, yaw, elbow, {end_effector: 0.189}]
home: [0.55, -0.64, 1.6, -0.35, -1.975]
limits: {position: 2.75, velocity: 2.0, acceleration: 0.5}
