# The default evaluation task (paper section IV-A): a 3-D spiral (helix)
# relative to the end effector's pose at `home`. The path starts at the start
# pose (on the circle; the centre is 0.08 m along -x), winds twice about the
# world z axis and rises 0.04 m per turn, at rest at both ends (quintic
# time-scaling over 30 s). Position is the high priority, orientation (held
# at the start orientation) the low one. See docs/tasks.md.
name: spiral
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
spiral: {radius: 0.08, pitch: 0.04, turns: 2, axis: [0, 0, 1], duration: 30}
