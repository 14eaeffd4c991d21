name: urdf_dir
urdf: .
ee_frame: tool
home: [0.1]
