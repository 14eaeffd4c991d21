name: bad_urdf
urdf: broken.urdf
ee_frame: tool
home: [0]
