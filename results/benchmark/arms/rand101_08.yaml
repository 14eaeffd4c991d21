# hmpc benchmark: arm 8 of `hmpc sweep --seed 101` (random limits):
# Y B45 E Y@-90 E@-90 EE0.189
name: rand101_08
modules: [{type: yaw}, {type: bend, angle: 45}, {type: elbow}, {type: yaw, twist: -90}, {type: elbow, twist: -90}, {type: end_effector, length: 0.189}]
home: [-0.43110046189592344, 0.042229001999012694, -1.657072917134975, 1.2116922466402609]
limits: {position: [[-1.8200620140677404, 1.983815973431612], [-0.966314026738661, 2.1051133916337577], [-2.513238058164748, 0.8483197432789278], [-2.317290154102263, 2.7393796391287144]]}
