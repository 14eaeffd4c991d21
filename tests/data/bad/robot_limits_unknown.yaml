name: lim_key
modules: [yaw, elbow]
home: [0, 0.5]
limits: {positon: 2.0}
