# Morphology A, 4 DoF: a yaw base under a planar three-elbow arm
# (yaw - elbow - elbow - elbow). Position is fully controllable; of the
# orientation only the pitch in the arm's plane and the heading are.
name: morphology_A
modules: [yaw, elbow, {link: 0.3}, elbow, {link: 0.2}, elbow, {end_effector: 0.189}]
home: [0, 1.0, -1.25, 1.5]
limits: {position: 2.75, velocity: 2.0, acceleration: 0.5}
