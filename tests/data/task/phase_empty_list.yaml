name: t
max_velocity: 0.05
max_acceleration: 0.05
phases: []
