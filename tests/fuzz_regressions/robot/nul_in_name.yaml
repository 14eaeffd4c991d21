name: "ab\0c"
modules: [yaw, elbow, {link: 0.3}, elbow]
home: [0, 0, 0]
