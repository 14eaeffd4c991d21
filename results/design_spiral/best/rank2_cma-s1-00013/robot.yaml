# Y L0.3 E@90 E@90 L0.2 E@180 B45@-90 E@180 EE0.189, mounted at xyz [-0.00474564, 0.0268767, 0.158812] m, rpy [-0.351414, -0.0473135, -0.179206] rad
# (the URDF's fixed joint 'mount'); written by hmpc design
name: robot
urdf: robot.urdf
ee_frame: ee_link
home: [-0.35540785804157582, -0.039735657924166348, -0.24193019717861766, 0.41765892965000201, 0.12829516604611246]
