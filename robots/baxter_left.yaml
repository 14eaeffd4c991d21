# The left arm of Rethink's Baxter from example-robot-data: s0 ... w2 to the
# left_gripper frame, with the URDF's limits (left_e1 in [-0.05, 2.62] rad,
# 1.5-4 rad/s). The head, the right arm and the fingers are off the chain and
# locked. No home: the home rule chooses it (docs/modules.md, "Home pose").
name: baxter_left
urdf: package://baxter_description/urdf/baxter.urdf
ee_frame: left_gripper
