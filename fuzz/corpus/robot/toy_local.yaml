name: toy_local
urdf: toy.urdf
ee_frame: tool
home: [0.2, 0.3]
limits: {position: 0.8, velocity: 1.0, acceleration: 0.25}
