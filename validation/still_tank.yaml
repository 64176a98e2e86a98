# The still tank of tests/test_still_water.py (0.4 m wide, water 0.3 m deep, dx = 0.0125 m: 768 fluid
# particles, c0 = 10 sqrt(gH), Shepard filter every 30 steps, 3 s, no settling phase) on the
# `recommended` preset with the test's artificial viscosity (alpha = 0.1; laminar + SPS leaves the
# lattice-relaxation currents undamped).  Check the last snapshot with validation/still_tank_check.py:
#   NUMBA_NUM_THREADS=1 sphframe run validation/still_tank.yaml -o tank.h5 [--set integrator.type=verlet]
#   python validation/still_tank_check.py tank.h5
name: still_tank
preset: recommended
dx: 0.0125
sound_speed_coefficient: 10
shepard_every: 30
viscosity: {type: artificial, alpha: 0.1}
scene:
  - {type: tank, lower: [0.0, 0.0], upper: [0.4, 0.45]}
  - {type: fluid_block, lower: [0.0, 0.0], upper: [0.4, 0.3]}
probes:
  - {type: energy, interval: 0.05}
time: {end: 3.0, output_interval: 1.0}
