# The arm of PAL's TIAGo (no hand) from example-robot-data: arm_1 ... arm_7
# to arm_tool_link, with the URDF's limits (arm_1 in [0, 2.75] rad, arm_4 in
# [-0.39, 2.36] rad). The torso's lift joint is on the base-to-tool chain
# and is locked at its lowest position (lock:), the head and the wheels are
# off the chain and locked at their neutral positions. No home: the home
# rule chooses it (docs/modules.md, "Home pose").
name: tiago_arm
urdf: package://tiago_description/robots/tiago_no_hand.urdf
ee_frame: arm_tool_link
lock: {torso_lift_joint: 0.0}
