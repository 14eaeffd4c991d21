name: both
urdf: broken.urdf
modules: [yaw]
home: [0]
