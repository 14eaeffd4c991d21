name: forms
modules: [yaw, elbow, {link: 0.3}, {bend: 30}, elbow, {end_effector: 0.1}]
home: [0, 0.5, 0.5]
