name: ur5_wrong_frame
urdf: package://ur_description/urdf/ur5_robot.urdf
ee_frame: tool9
home: [0, -1.57, 1.57, 0, 1.57, 0]
