# A 3-joint URDF arm for the physics plant's body checks (docs/errors.md, P*).
name: huge_inertia
urdf: huge_inertia.urdf
ee_frame: ee
home: [0, 0.5, 0.5]
