name: lock_modules
modules: [yaw, elbow]
lock: {joint_1: 0}
