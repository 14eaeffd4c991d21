name: each
modules: [yaw, elbow]
home: [0, 0]
limits:
  acceleration: []
