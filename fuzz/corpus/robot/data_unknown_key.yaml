name: bad_key
modules: [yaw, elbow]
home: [0, 0.5]
limts: {position: 2.0}
