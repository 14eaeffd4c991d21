# Kinova Jaco 2 j2s6s200 (6 DoF, spherical wrist) from example-robot-data.
# Joints 1, 4 and 6 are continuous in the URDF; hmpc gives them the default
# +-2.75 rad (docs/modules.md: a joint without position limits). Joints 2, 3
# and 5 keep the URDF's one-sided ranges (e.g. joint 2 in [0.82, 5.46] rad)
# and every joint its velocity (0.63-0.84 rad/s). The fingers are off the
# chain and locked. No home: the home rule chooses it (docs/modules.md,
# "Home pose").
name: kinova_j2s6s200
urdf: package://kinova_description/robots/kinova.urdf
ee_frame: j2s6s200_end_effector
