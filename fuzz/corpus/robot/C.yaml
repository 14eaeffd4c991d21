# Morphology C, 5 DoF: yaw - elbow - (45 deg bend) - elbow - yaw - elbow, with a
# bent upper arm and a wrist elbow twisted by 90 deg about the chain.
name: morphology_C
modules:
  - yaw
  - elbow
  - {bend: 45}
  - elbow
  - {link: 0.2}
  - yaw
  - {type: elbow, twist: 90}
  - {end_effector: 0.189}
home: [0, 0, -1.5, 1.0, -1.5]
limits: {position: 2.75, velocity: 2.0, acceleration: 0.5}
