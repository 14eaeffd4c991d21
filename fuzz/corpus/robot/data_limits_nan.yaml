name: nan_limits
modules: [yaw, elbow]
home: [0, 0.5]
limits: {position: 2.75, velocity: .nan}
