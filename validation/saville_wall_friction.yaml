# Saville configuration 1 at dx = 0.1 m with the recommended physics and free-slip walls
# (boundary.viscosity_factor = 0: the dynamic wall particles exert no viscous force, laminar or SPS,
# on the fluid; their pressure still holds it off): the cause "the walls' friction on the run-up"
# measured on its own (docs/records/validation.md, "Saville: causes").  The bore runs up the 1:3 face in a
# layer a few particles thick, where no-slip-like wall particles drag it; SPHysics' repulsive walls
# (the paper's) act only along the normal.  Compare with the recommended row of
# validation/results/saville_kernel_correction (the same physics with the walls' friction, 46.7e-3):
#   sphframe sweep validation/saville_wall_friction.yaml --out validation/results/saville_wall_friction
#   python validation/saville_causes.py validation/results/saville_wall_friction:1
experiment: ../examples/saville_1to3.yaml
set: [time.end=45.0, output.snapshots=false, checkpoint.wall_interval=300, "probes.0.x=[1.5, 6.0, 12.0, 18.0, 24.75]"]
grid:
  dx: [0.1]
methods:
  free_slip: [kernel.type=wendland_c2, h_factor=1.1, boundary.type=dynamic, density_diffusion=0.1,
              boundary.viscosity_factor=0.0]
metrics:
  - {type: mu, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: sigma, n1: 2, n2: 6, period: 4.73, height: 1.0}
  - {type: gauge_height, column: eta_x6, n1: 2, n2: 6}
  - {type: gauge_height, column: eta_x24.75, n1: 2, n2: 6, name: H_toe}
  - n_lost
  - wall_time
workers: 1
threads_per_worker: 2
