modules: [yaw, {bend: 179.9999}, elbow, {link: 1e300}]
home: [0, 0]
