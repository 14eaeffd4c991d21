# hmpc benchmark: arm 6 of `hmpc sweep --seed 101` (random limits):
# E E@-90 E@90 L0.3 Y@-90 B45 E EE0.189
name: rand101_06
modules: [{type: elbow}, {type: elbow, twist: -90}, {type: elbow, twist: 90}, {type: link, length: 0.3}, {type: yaw, twist: -90}, {type: bend, angle: 45}, {type: elbow}, {type: end_effector, length: 0.189}]
home: [-0.17220325685168458, -0.4374948879435965, 1.4573137860208325, -0.11221620662569132, -0.8725906609990615]
limits: {position: [[-1.6114139486962746, 0.6231935622762221], [-2.175795229509814, 1.6151617496305577], [-1.336676910149709, 2.7109513949849013], [-2.730804096329448, 2.4803124511402816], [-1.669989188465907, 0.17110075740898312]]}
