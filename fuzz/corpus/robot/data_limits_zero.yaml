name: zero_limits
modules: [yaw, elbow]
home: [0, 0.0]
limits: {position: 0}
