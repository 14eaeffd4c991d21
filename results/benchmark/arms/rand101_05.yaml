# hmpc benchmark: arm 5 of `hmpc sweep --seed 101` (random limits):
# E L0.2@-90 Y@-90 E@90 Y EE0.189
name: rand101_05
modules: [{type: elbow}, {type: link, twist: -90, length: 0.2}, {type: yaw, twist: -90}, {type: elbow, twist: 90}, {type: yaw}, {type: end_effector, length: 0.189}]
home: [-0.39818352647295163, -0.740711572653449, -1.6522674431875295, -0.5740421458711671]
limits: {position: [[-1.7420724682530964, 1.322271343634047], [-1.945939070427739, 1.7842670377461294], [-2.3149969243202735, -0.16410964582296028], [-2.434451067471764, 2.6675086597586817]]}
