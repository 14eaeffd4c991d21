# hmpc benchmark: arm 4 of `hmpc sweep --seed 1` (random limits):
# E B45 E E L0.1@90 E@90 E@-90 EE0.189
name: rand1_04
modules: [{type: elbow}, {type: bend, angle: 45}, {type: elbow}, {type: elbow}, {type: link, twist: 90, length: 0.1}, {type: elbow, twist: 90}, {type: elbow, twist: -90}, {type: end_effector, length: 0.189}]
home: [-0.36131379113074147, -0.6181932465078832, 0.8267773293238738, -0.2673299672160102, -0.014395708047524325]
limits: {position: [[-2.2445904753361545, 2.668433281376855], [-1.634191002518955, 0.2159196434128352], [-2.6336414427111783, 2.038665935394816], [-1.7789245026232128, 2.4881483093890977], [-1.9773035375223578, 2.6988868730516278]]}
