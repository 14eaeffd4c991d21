# Y L0.2@-90 E@-90 L0.1@180 E@180 E@-90 B45@90 E@180 EE0.189, mounted at xyz [0.0219571, 0.061411, 0.219783] m, rpy [-0.733324, 0.405835, -0.632476] rad
# (the URDF's fixed joint 'mount'); written by hmpc design
name: robot
urdf: robot.urdf
ee_frame: ee_link
home: [0.5714327790024053, -0.066338579362481498, -0.36458534746083937, -0.2653449131184924, 0.24143716293125642]
