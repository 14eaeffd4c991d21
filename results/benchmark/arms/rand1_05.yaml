# hmpc benchmark: arm 5 of `hmpc sweep --seed 1` (random limits):
# Y E@-90 E Y EE0.189
name: rand1_05
modules: [{type: yaw}, {type: elbow, twist: -90}, {type: elbow}, {type: yaw}, {type: end_effector, length: 0.189}]
home: [-0.2501327866457099, -0.14789973254392705, -1.4357291504253937, -0.18633753929206298]
limits: {position: [[-2.609239371278266, 2.6273827882196366], [-0.7414777264661958, 1.3362299206369523], [-2.1474453591634965, 0.6937613761709076], [-2.6108066646668067, 1.8257646265477523]]}
