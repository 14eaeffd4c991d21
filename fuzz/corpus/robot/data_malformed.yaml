name: broken
modules: [yaw, elbow
home: [0, 0]
