# Morphology E, 6 DoF: an anthropomorphic order, yaw - elbow - elbow (upper and
# fore arm links) then a yaw - elbow - yaw wrist.
name: morphology_E
modules:
  - yaw
  - elbow
  - {link: 0.25}
  - elbow
  - {type: link, length: 0.1}
  - yaw
  - {type: elbow, twist: 90}
  - yaw
  - {end_effector: 0.189}
home: [0, -0.25, 1.5, -1.25, -1.5, 1.5]
limits: {position: 2.75, velocity: 2.0, acceleration: 0.5}
