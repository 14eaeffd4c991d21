# hmpc benchmark: arm 2 of `hmpc sweep --seed 1` (random limits):
# E Y E Y EE0.189
name: rand1_02
modules: [{type: elbow}, {type: yaw}, {type: elbow}, {type: yaw}, {type: end_effector, length: 0.189}]
home: [0.14160392540853517, -0.3849652699707107, 1.2114110183173945, -1.129176984253163]
limits: {position: [[-0.9992635521003372, 1.5886548047998532], [-2.4800328208513736, 2.4936707878728233], [-2.5550522289035187, 2.6878996778423283], [-2.1523954807418546, 0.5425205556604498]]}
