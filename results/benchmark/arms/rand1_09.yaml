# hmpc benchmark: arm 9 of `hmpc sweep --seed 1` (random limits):
# E Y E@-90 Y EE0.189
name: rand1_09
modules: [{type: elbow}, {type: yaw}, {type: elbow, twist: -90}, {type: yaw}, {type: end_effector, length: 0.189}]
home: [0.22188997268117283, -1.2560472005539594, 1.2120229399728117, -0.1631558623845748]
limits: {position: [[-1.0669953782650625, 1.1080300186311354], [-2.171013621710487, 0.8562356418733295], [-1.6499279906558308, 2.3355289609313425], [-2.0901728404123205, 2.7364534370958142]]}
