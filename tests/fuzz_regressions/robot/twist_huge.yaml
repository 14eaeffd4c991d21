modules: [yaw, {type: elbow, twist: 1e300}, {link: 0.3}, elbow]
home: [0, 0, 0]
