# Per-joint limit overrides (tests/unit/robot/test_robot_loader.cpp).
name: toy_per_joint
urdf: packages/toy_description/urdf/toy.urdf
ee_frame: tool
home: [0.2, 0.3]
limits:
  position: [[-0.5, 2.0], [0.0, 0.9]]
  velocity: [0.7, 1.1]
  acceleration: [0.3, 0.6]
  effort: [4, 6]
