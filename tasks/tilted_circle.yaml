# A held-out task of the tuning procedure (docs/tuning.md): one flat circle
# of 0.06 m radius about an axis tilted 45 degrees from world z toward x,
# relative to the start pose, rest to rest over 20 s. Position is the high
# priority, orientation (held at the start orientation) the low one.
name: tilted_circle
frame: start
priorities: {high: [x, y, z], low: [rx, ry, rz]}
spiral: {radius: 0.06, pitch: 0.0, turns: 1, axis: [1, 0, 1], duration: 20}
