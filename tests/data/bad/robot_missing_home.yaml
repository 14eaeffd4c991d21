name: no_home
modules: [yaw, elbow]
