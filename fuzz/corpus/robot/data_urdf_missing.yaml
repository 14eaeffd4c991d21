name: no_urdf
urdf: does_not_exist.urdf
ee_frame: tool
home: [0]
