name: toy
urdf: package://toy_description/urdf/toy.urdf
ee_frame: tool
home: [0.2, 0.3]
