# Saville configuration 1 at dx = 0.1 m with a flat 25 m longer (27.25 m instead of 2.25 m): the cause
# "the flume drains into the reservoir" measured on its own (docs/records/validation.md, "Saville: causes").
# Overtopped water never comes back, so the mean level in front of the structure falls as the run goes
# on; doubling the water's plan area in front of the toe (about 27 m to 52 m) halves that fall.  Every
# gauge but the paddle's (1.5 m) and the overtopping section move 25 m with the structure, so 31.0 m
# is the short flume's 6 m gauge (2.6 m deep) and 49.75 m its toe (0.75 m deep); the waves reach the
# structure about 5 s later (c = L/T = 4.9 m/s), hence 50 s.  Compare with the recommended row of
# validation/results/saville_kernel_correction (the same code and physics on the 2.25 m flat):
#   sphframe sweep validation/saville_long_flat.yaml --out validation/results/saville_long_flat
#   python validation/saville_causes.py validation/results/saville_long_flat:1 --gauge eta_x31
experiment: ../examples/saville_1to3.yaml
set: [time.end=50.0, output.snapshots=false, checkpoint.wall_interval=300,
      scene.0.segments.0.length=27.25, "probes.0.x=[1.5, 31.0, 37.0, 43.0, 49.75]", probes.1.x=53.5]
grid:
  dx: [0.1]
methods:
  recommended: [kernel.type=wendland_c2, h_factor=1.1, boundary.type=dynamic, density_diffusion=0.1]
metrics:
  - {type: mu, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: sigma, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: gauge_height, column: eta_x31, n1: 2, n2: 6}
  - {type: gauge_height, column: eta_x49.75, n1: 2, n2: 6, name: H_toe}
  - n_lost
  - wall_time
workers: 1
threads_per_worker: 2
