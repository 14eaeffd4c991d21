# hmpc benchmark: arm 1 of `hmpc sweep --seed 1` (random limits):
# E L0.1 Y E@-90 L0.1@90 E L0.15@-90 E EE0.189
name: rand1_01
modules: [{type: elbow}, {type: link, length: 0.1}, {type: yaw}, {type: elbow, twist: -90}, {type: link, twist: 90, length: 0.1}, {type: elbow}, {type: link, twist: -90, length: 0.15}, {type: elbow}, {type: end_effector, length: 0.189}]
home: [-1.476669500587081, -1.3209412214785543, 1.2451063097930857, 1.2288616214912782, 1.089536138234894]
limits: {position: [[-2.655404603752573, -0.6099795010723295], [-2.145854591221391, -0.2921003726556386], [0.5602167010293435, 2.091832861826057], [-2.745727929748506, 2.689017970180876], [-0.3551202493828951, 2.4592281183222804]]}
