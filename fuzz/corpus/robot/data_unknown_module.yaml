name: bad_module
modules:
  - yaw
  - elbw
  - {end_effector: 0.189}
home: [0, 0]
