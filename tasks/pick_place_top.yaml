# Pick-and-place with a top grasp (paper section IV-B), relative to the start
# pose (frame: start): the arm's home has the gripper pointing down, and the
# container (liquid-filled) stands 0.15 m below and 0.14 m away from it.
# Positions are offsets in world axes (m), rpy rotations applied in world axes
# to the start orientation (rad). Written for 5-DoF arms: a 6-D pose cannot be
# held, so no phase puts more than 5 directions in `high`, and rz (rotation
# about the vertical, the container's symmetry axis) is never required.
name: pick_place_top
frame: start
max_velocity: 0.05            # m/s, every phase unless it says otherwise
max_acceleration: 0.05        # m/s^2
max_angular_velocity: 0.3     # rad/s
max_angular_acceleration: 0.2 # rad/s^2
phases:
  # Where the gripper is matters; orientation follows where it can (rx, ry:
  # the 2 DoF the position leaves on a 5-DoF arm).
  - name: approach
    target: {position: [0.10, 0.10, -0.05]}
    priorities: {high: [x, y, z], low: [rx, ry]}
  # From here to the release the gripper must stay vertical: rx, ry join
  # the position in the high level (5 directions for 5 joints).
  - name: grasp
    target: {position: [0.10, 0.10, -0.15]}
    max_velocity: 0.03
    priorities: {high: [x, y, z, rx, ry], low: []}
    hold: 0.5
    gripper: close
  - name: lift
    target: {position: [0.10, 0.10, -0.03]}
    priorities: {high: [x, y, z, rx, ry], low: []}
  # Keep the liquid upright: the container's up axis is world z at the
  # grasp, so rx, ry (world axes) must stay at their grasp values.
  - name: transport
    target: {position: [0.10, -0.10, -0.03]}
    priorities: {high: [x, y, z, rx, ry], low: []}
  - name: place
    target: {position: [0.10, -0.10, -0.15]}
    max_velocity: 0.03
    priorities: {high: [x, y, z, rx, ry], low: []}
    hold: 0.5
    gripper: open
  - name: retreat
    target: {position: [0.10, -0.10, -0.03]}
    priorities: {high: [x, y, z], low: [rx, ry]}
