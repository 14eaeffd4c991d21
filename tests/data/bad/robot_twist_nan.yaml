name: twist_nan
modules: [yaw, {type: elbow, twist: .nan}]
home: [0, 0.5]
