# Saville configuration 1 at dx = 0.1 m with the recommended physics and a piston stroke 8.7 % larger
# (amplitude 0.678 m instead of 0.624 m): the cause "the wave height" measured on its own
# (docs/records/validation.md, "Saville: causes").  With 0.624 m (half the linear Biesel stroke for H = 1.0 m)
# the gauge at x = 6 m, on the foreshore 2.6 m deep, reads H = 0.92-0.93 m over waves 2-6 at every dx
# from 0.1 to 0.05 m: the wave reaching the structure is 7-8 % below the paper's nominal 1.0 m.
# 0.678 = 0.624 / 0.92 aims at H = 1.0 m there.  mu stays normalised by the nominal H = 1.0 m, as the
# paper's Table 2, so the run says how much of the gap to the paper's 61.2e-3 a 1.0 m wave closes.
# Compare with the recommended row of validation/results/saville_kernel_correction (0.624 m: 46.7e-3):
#   sphframe sweep validation/saville_wave_height.yaml --out validation/results/saville_wave_height
#   python validation/saville_causes.py validation/results/saville_wave_height:1
experiment: ../examples/saville_1to3.yaml
set: [time.end=45.0, output.snapshots=false, checkpoint.wall_interval=300, "probes.0.x=[1.5, 6.0, 12.0, 18.0, 24.75]"]
grid:
  wavemakers.0.amplitude: [0.678]
  dx: [0.1]
methods:
  recommended: [kernel.type=wendland_c2, h_factor=1.1, boundary.type=dynamic, density_diffusion=0.1]
metrics:
  - {type: mu, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: sigma, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: gauge_height, column: eta_x6, n1: 2, n2: 6}
  - {type: gauge_height, column: eta_x1.5, n1: 2, n2: 6, name: H_1.5m}
  - {type: gauge_height, column: eta_x24.75, n1: 2, n2: 6, name: H_toe}
  - n_lost
  - wall_time
workers: 1
threads_per_worker: 2
