# Universal Robots UR10 from example-robot-data, as its URDF gives it: limits
# (+-2 pi rad on five joints, +-pi on the elbow; 2.16-3.2 rad/s) and efforts
# are the URDF's, acceleration the default 0.5 rad/s^2. No home: the model
# chooses one by the home rule (docs/modules.md, "Home pose").
name: ur10
urdf: package://ur_description/urdf/ur10_robot.urdf
ee_frame: tool0
