name: count
urdf: packages/toy_description/urdf/toy.urdf
ee_frame: tool
home: [0.2, 0.3]
limits:
  velocity: [1.0, 1.0, 1.0]
