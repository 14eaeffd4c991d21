# The SO-100 arm (The Robot Studio / LeRobot) from example-robot-data: five
# arm joints to the gripper link (the jaw's own joint is off that chain and
# locked), with the URDF's one-sided limits (shoulder_lift [0, 3.5] rad,
# elbow_flex [-3.14, 0] rad) and 1 rad/s. Five DoF: position is tracked
# exactly, orientation (the low priority) as well as the remaining freedom
# allows. No home: the home rule chooses it (docs/modules.md, "Home pose").
name: so100
urdf: package://so_arm_description/urdf/so100.urdf
ee_frame: gripper
