# Franka Emika Panda from example-robot-data. The two finger joints are off
# the base-to-panda_hand chain and are locked at load: 7 DoF remain.
# Position limits are the URDF's (asymmetric, e.g. joint 4 in [-3.07, -0.07]).
name: panda
urdf: package://panda_description/urdf/panda.urdf
ee_frame: panda_hand
home: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
limits: {velocity: 2.0, acceleration: 0.5}
