name: neg_link
modules: [yaw, {link: -0.3}, elbow]
home: [0, 0.5]
