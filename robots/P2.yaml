# P2, 5 DoF, non-redundant: a different module order from P1, yaw - elbow -
# (0.25 m link) - elbow - yaw - elbow: a vertical base axis, shoulder and
# elbow in one plane, then a wrist yaw and a wrist elbow. For the
# pick-and-place experiment (paper section IV-B). Home: the gripper points
# straight down (ee z axis along -world z, within 0.01 rad), 0.61 m from the
# base at 0.25 m height, away from singularities (smallest singular value of
# the [x y z rx ry] Jacobian rows: 0.21).
name: P2
modules: [yaw, elbow, {link: 0.25}, elbow, yaw, elbow, {end_effector: 0.189}]
home: [-0.44, -0.51, 1.5, 0.0, -1.14]
limits: {position: 2.75, velocity: 2.0, acceleration: 0.5}
