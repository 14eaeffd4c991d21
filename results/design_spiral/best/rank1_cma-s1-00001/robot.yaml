# Y L0.2 E@-90 E@90 E@-90 B45@-90 E EE0.189, mounted at xyz [-0.0283351, 0.0320273, 0.140399] m, rpy [0.0414991, 0.22866, -0.910357] rad
# (the URDF's fixed joint 'mount'); written by hmpc design
name: robot
urdf: robot.urdf
ee_frame: ee_link
home: [-0.336493275591772, -0.037127790223771356, -0.34601292151427221, -0.020830531100205607, -0.35275218730293917]
