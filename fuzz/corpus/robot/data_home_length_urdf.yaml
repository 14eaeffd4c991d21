name: ur5_short_home
urdf: package://ur_description/urdf/ur5_robot.urdf
ee_frame: tool0
home: [0, -1.57, 1.57]
