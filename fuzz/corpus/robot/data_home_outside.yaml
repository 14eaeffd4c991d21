name: home_outside
modules: [yaw, elbow, elbow]
home: [0, 3.0, 0.5]
