urdf: toy.urdf
ee_frame: tool
home: [0.1, .nan]
