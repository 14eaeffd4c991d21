# hmpc benchmark: arm 0 of `hmpc sweep --seed 1` (random limits):
# E B45 E@-90 E L0.1@180 Y E EE0.189
name: rand1_00
modules: [{type: elbow}, {type: bend, angle: 45}, {type: elbow, twist: -90}, {type: elbow}, {type: link, twist: 180, length: 0.1}, {type: yaw}, {type: elbow}, {type: end_effector, length: 0.189}]
home: [-0.5902816830751214, 0.3698998388373913, 1.24829805663754, 0.41702486127543115, 1.7392440590472722]
limits: {position: [[-1.4540878180529215, 1.6416114268144357], [-2.5286569204721214, 1.595821100646046], [-0.9817564495953095, 2.516702310983061], [-1.7382962832234008, 1.742663808484867], [0.0037417670182584573, 2.5351335637919843]]}
