name: "\x00<>&\"x"
modules: [yaw]
home: [0]
