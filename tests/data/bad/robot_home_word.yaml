name: home_word
modules: [yaw, elbow]
home: automatic
