# hmpc benchmark: arm 3 of `hmpc sweep --seed 101` (random limits):
# E E@180 L0.15@-90 E@90 B45@-90 Y@90 B45@-90 E E EE0.189
name: rand101_03
modules: [{type: elbow}, {type: elbow, twist: 180}, {type: link, twist: -90, length: 0.15}, {type: elbow, twist: 90}, {type: bend, twist: -90, angle: 45}, {type: yaw, twist: 90}, {type: bend, twist: -90, angle: 45}, {type: elbow}, {type: elbow}, {type: end_effector, length: 0.189}]
home: [0.44242021808771304, 1.3425952899561153, -0.720589619747618, 0.6317490051254321, -0.9314584681066667, 0.6958389510187298]
limits: {position: [[-1.1145786687251367, 1.2506827365193123], [0.1040631055056851, 2.489647119472019], [-2.487720658701138, 2.3815691753188353], [-0.9598335085746303, 1.3549329321240802], [-1.573102769067917, 0.6535559621016018], [-1.5481140978579326, 1.575206110784148]]}
