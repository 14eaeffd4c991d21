# A 3-joint URDF arm for the physics plant's body checks (docs/errors.md, P*).
name: no_inertial
urdf: no_inertial.urdf
ee_frame: ee
home: [0, 0.5, 0.5]
