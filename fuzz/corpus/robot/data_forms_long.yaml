name: forms
modules:
  - {type: yaw, twist: 0}
  - {type: elbow}
  - {type: link, length: 0.3}
  - {type: bend, angle: 30}
  - {type: elbow, twist: 0}
  - {type: end_effector, length: 0.1}
home: [0, 0.5, 0.5]
