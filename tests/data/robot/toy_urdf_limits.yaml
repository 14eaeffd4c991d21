# No overrides: every limit the URDF gives is kept (tests/unit/robot/test_robot_loader.cpp).
name: toy_urdf_limits
urdf: packages/toy_description/urdf/toy.urdf
ee_frame: tool
home: [0.2, 0.3]
