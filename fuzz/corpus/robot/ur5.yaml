# Universal Robots UR5 from example-robot-data (the URDF is found in the
# installed package, not copied). Limits: the paper's evaluation values.
name: ur5
urdf: package://ur_description/urdf/ur5_robot.urdf
ee_frame: tool0
home: [0, -1.57, 1.57, 0, 1.57, 0]
limits: {position: 2.75, velocity: 2.0, acceleration: 0.5}
