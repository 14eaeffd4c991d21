name: vneg
modules: [yaw, elbow]
home: [0, 0.5]
limits: {velocity: -2.0}
