name: home_type
modules: [yaw, elbow]
home: [0, abc]
