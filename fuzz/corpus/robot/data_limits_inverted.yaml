name: inverted_limits
modules: [yaw, elbow]
home: [0, 0.5]
limits:
  position: 2.75
  velocity: 2.0
  acceleration: -0.5
