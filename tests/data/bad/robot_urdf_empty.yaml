name: urdf_empty
urdf: empty.urdf
ee_frame: tool
home: [0.1]
