# Saville's 1:3 seawall, configuration 1 (examples/saville_1to3.yaml), at dx = 0.1 m with the recommended
# physics, with and without the kernel gradient correction of the pressure force (plugins/terms.py,
# KernelCorrection), a gauge at the toe (x = 24.75 m, 0.75 m deep) added (docs/records/validation.md, "Saville"):
#   sphframe sweep validation/saville_kernel_correction.yaml --out validation/results/saville_kernel_correction
experiment: ../examples/saville_1to3.yaml
set: [time.end=45.0, output.snapshots=false, checkpoint.wall_interval=300, "probes.0.x=[1.5, 6.0, 12.0, 18.0, 24.75]"]
grid:
  dx: [0.1]
methods:
  kernel_correction: [kernel.type=wendland_c2, h_factor=1.1, boundary.type=dynamic, density_diffusion=0.1,
                      "terms=[{type: kernel_correction}]"]
  recommended: [kernel.type=wendland_c2, h_factor=1.1, boundary.type=dynamic, density_diffusion=0.1]
metrics:
  - {type: mu, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: sigma, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: gauge_height, column: eta_x6, n1: 2, n2: 6}
  - {type: gauge_height, column: eta_x24.75, n1: 2, n2: 6, name: H_toe}
  - n_lost
  - wall_time
workers: 1
threads_per_worker: 2
