modules: [yaw, {bend: 180}, elbow]
home: [0, 0]
