name: inf_limits
modules: [yaw, elbow]
home: [0, 0.5]
limits: {position: .inf}
