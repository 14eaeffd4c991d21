name: pair
urdf: packages/toy_description/urdf/toy.urdf
ee_frame: tool
home: [0.2, 0.3]
limits:
  position: [[-1, 1], [0.5]]
