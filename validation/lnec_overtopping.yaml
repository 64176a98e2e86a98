# LNEC 2:3 seawall (the paper's case 3.2, Table 6): the mean overtopping discharge over waves 2-7 that
# reach the structure, of a 60 s run, at two resolutions, with the recommended wave settings (Wendland
# C2, h = 1.1 sqrt 2 dx, dynamic walls, delta-SPH 0.1, laminar + SPS).  The paper: 1.1e-3 m^3/s/m measured
# (five tests, 0.9-1.2), 1.10e-3 its SPHysics run at dx = 0.01292 m.  That is 4.2e-3 m^3/m a wave, about
# 25 particles of the paper's dx^2 but only 2.6 of dx = 0.04 m and 1.2 of 0.06 m: at these resolutions the
# discharge is counted in single particles (the `q` row says how many, docs/records/validation.md "LNEC").
#   sphframe sweep validation/lnec_overtopping.yaml --out validation/results/lnec_overtopping
# One worker of 2 threads (the machine's 2 cores: run nothing beside it); a restart file every 5 min, so
# the same command resumes a cut run.
experiment: ../examples/lnec_2to3.yaml
set: [time.end=60.0, output.snapshots=false, checkpoint.wall_interval=300]
grid:
  dx: [0.06, 0.04]
methods:
  recommended: [kernel.type=wendland_c2, h_factor=1.1, boundary.type=dynamic, density_diffusion=0.1]
metrics:
  - {type: q, n1: 2, n2: 7, period: 3.79, height: 0.40}
  - {type: mu, n1: 2, n2: 7, period: 3.79, height: 0.40}
  - {type: sigma, n1: 2, n2: 7, period: 3.79, height: 0.40}
  - {type: gauge_height, column: eta_x5, n1: 2, n2: 6, name: H_incident}
  - {type: gauge_height, column: eta_x20, n1: 2, n2: 6, name: H_10m}
  - n_lost
  - wall_time
workers: 1
threads_per_worker: 2
