# hmpc benchmark: arm 3 of `hmpc sweep --seed 1` (random limits):
# Y E Y L0.1@90 Y@-90 E@90 EE0.189
name: rand1_03
modules: [{type: yaw}, {type: elbow}, {type: yaw}, {type: link, twist: 90, length: 0.1}, {type: yaw, twist: -90}, {type: elbow, twist: 90}, {type: end_effector, length: 0.189}]
home: [0.09598797938277115, -0.40973497443241236, -1.0159635737521415, 0.009367804465267637, 1.252335013883903]
limits: {position: [[-2.1532593736798655, 1.6246561043445116], [-2.5167862967140335, 1.1291651208958986], [-2.4616124753660773, 0.09564482527276885], [-0.9712640129940238, 0.6035385359006624], [-2.022263951466601, 2.632331879827878]]}
