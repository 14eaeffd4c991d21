# Pick-and-place with a side grasp (paper section IV-B), relative to the start
# pose (frame: start). The gripper turns from pointing down to pointing along
# world -x (rpy [0, pi/2, 0] about world y) on the way to the pre-grasp,
# enters 0.08 m towards the container along its own axis, lifts, carries it
# 0.2 m along -y, sets it down and backs out. Written for 5-DoF arms: a 6-D
# pose cannot be held, so no phase puts more than 5 directions in `high`, and
# rz (rotation about the vertical, the container's symmetry axis) is never
# required.
name: pick_place_side
frame: start
max_velocity: 0.05            # m/s, every phase unless it says otherwise
max_acceleration: 0.05        # m/s^2
max_angular_velocity: 0.3     # rad/s
max_angular_acceleration: 0.2 # rad/s^2
phases:
  # Position first; the 90 deg turn of the gripper is tracked with the 2
  # DoF that remain (rx, ry).
  - name: approach
    target: {position: [0.02, 0.10, -0.10], rpy: [0, 1.5708, 0]}
    priorities: {high: [x, y, z], low: [rx, ry]}
  # The grasp orientation matters now: gripper axis horizontal.
  - name: grasp
    target: {position: [-0.06, 0.10, -0.10]}
    max_velocity: 0.03
    priorities: {high: [x, y, z, rx, ry], low: []}
    hold: 0.5
    gripper: close
  - name: lift
    target: {position: [-0.06, 0.10, 0.02]}
    priorities: {high: [x, y, z, rx, ry], low: []}
  # Keep the liquid upright: rx, ry (world axes) stay at their grasp values.
  - name: transport
    target: {position: [-0.06, -0.10, 0.02]}
    priorities: {high: [x, y, z, rx, ry], low: []}
  - name: place
    target: {position: [-0.06, -0.10, -0.10]}
    max_velocity: 0.03
    priorities: {high: [x, y, z, rx, ry], low: []}
    hold: 0.5
    gripper: open
  - name: retreat
    target: {position: [0.02, -0.10, -0.10]}
    priorities: {high: [x, y, z], low: [rx, ry]}
