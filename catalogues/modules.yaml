# The module catalogue of `hmpc design` (docs/design.md): which modules of
# the module library (docs/modules.md) a design may use, how many of each the
# lab holds, and each one's mass (kg) and cost.
#
# Masses: docs/modules.md, "Module data" (active modules: proximal + distal
# body of the Dynamics table; straight links: the library's assumption of
# 4.0 kg/m x L; end effector: its 0.5 kg assumption). They only break ties
# between designs; the physics plant takes its masses from the generated
# URDF (docs/modules.md, "Dynamics"), not from here.
#
# Costs are an ASSUMPTION, not data: relative units (think EUR) with an
# active module (motor, gearbox, drive) about ten times a passive one. No
# price list of the CONCERT modules is public.
#
# Counts: what one design may use at most; a design that needs more of a
# module than its count is rejected (not scored), with the reason.
name: concert_genB
modules:
  yaw: {count: 4, mass: 4.154, cost: 4000}
  elbow: {count: 4, mass: 4.762, cost: 4500}
  link:
    - {length: 0.1, count: 2, mass: 0.4, cost: 300}
    - {length: 0.2, count: 2, mass: 0.8, cost: 350}
    - {length: 0.3, count: 2, mass: 1.2, cost: 400}
  bend:
    - {angle: 45, count: 2, mass: 4.86, cost: 500}
  end_effector:
    - {length: 0.189, count: 1, mass: 0.5, cost: 200}
# Twists (deg) a module may be mounted with on the previous one's output:
# the connectors are square, so multiples of 90.
twists: [0, 90, -90, 180]
# Where the arm may be mounted: the base frame's position (m, world) and
# roll, pitch, yaw (deg; R = Rz(yaw) Ry(pitch) Rx(roll)) within these boxes.
mounting:
  position: {x: [-0.2, 0.2], y: [-0.2, 0.2], z: [0.0, 0.3]}
  rpy: {roll: [-90, 90], pitch: [-90, 90], yaw: [-180, 180]}
# Home configuration: every joint within +-range rad (inside the default
# +-2.75 rad limits, leaving the task room to move).
home: {range: 2.0}
