name: per_joint
modules: [yaw, elbow, {link: 0.3}, elbow]
home: [0, 0.5, 0.5]
limits:
  position: [[-1, 1], [0, 2], [-0.5, 2.5]]
  velocity: [1, 2, 1.5]
  acceleration: 0.4
  effort: [3, 4, 5]
