name: link_no_length
modules: [yaw, link, elbow]
home: [0, 0.5]
