name: lock_unknown
urdf: package://ur_description/urdf/ur5_robot.urdf
ee_frame: tool0
lock: {elbow: 0.5}
