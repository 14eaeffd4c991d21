# The paper preset (Algorithm 1) with a longer horizon: tests/integration/test_presets.cpp.
preset: paper
N_h: 12
N_l: 12
