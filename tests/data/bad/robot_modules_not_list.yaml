name: modules_map
modules: yaw
home: [0]
