name: k
[modules]: [yaw]
home: [0]
