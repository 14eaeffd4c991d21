name: duplicate
modules: [yaw, elbow]
home: [0, 0.5]
home: [0, 0.7]
