# hmpc at 1 kHz (docs/performance.md, "1 kHz"): dt = 1 ms, and the levels'
# horizons N_h = N_l = 10 steps, 10 ms. The default horizons in seconds
# (0.1 s: 100 steps) make the step 70 times the budget (docs/decisions.md,
# "A 1 kHz step with the 100 Hz horizons in seconds"): the look-ahead is
# the planner's, whose horizon, knots and period are in seconds and stay
# the defaults (2 s, 0.1 s, 0.1 s: 100 periods per replanning), run in
# slices after the commands (planner_mode: sliced), 4 units per period. The step keeps a budget of half the
# period (step_degrade: a step that would exceed it degrades).
dt: 0.001
N_h: 10
N_l: 10
planner_mode: sliced
planner_slice_work: 4
step_budget: 0.5
step_degrade: true
