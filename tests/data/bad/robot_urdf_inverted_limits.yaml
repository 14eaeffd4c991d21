name: urdf_bad_limits
urdf: bad_limits.urdf
ee_frame: tool
home: [0.1]
