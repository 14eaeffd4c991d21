name: bad_module_key
modules:
  - yaw
  - {type: link, lenght: 0.3}
  - elbow
home: [0, 0.5]
