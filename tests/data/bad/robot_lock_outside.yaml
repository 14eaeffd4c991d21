name: lock_outside
urdf: package://ur_description/urdf/ur5_robot.urdf
ee_frame: tool0
lock: {elbow_joint: 4.0}
