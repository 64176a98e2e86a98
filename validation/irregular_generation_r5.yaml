# validation/irregular_generation.py's flume at Hm0/dx = 5, flat 2.6 Lp, written by
#   python validation/irregular_generation.py --resolution 5 --flume 2.6 --write-experiment validation/irregular_generation_r5.yaml
# Sweep it (e.g. --method recommended --method laminar:viscosity.type=laminar --out DIR), then
#   python validation/irregular_generation.py --resolution N --flume L --analyse-run DIR/runs/KEY.h5
name: irregular_generation
dx: 0.01
h_factor: 1.1
density_diffusion: 0.1
scene:
- type: flume
  still_water_level: 0.2
  segments:
  - type: flat
    length: 2.7227136331111543
  behind_paddle: 0.1
time:
  end: 12.557543691612473
  output_interval: 12.557543691612473
output:
  snapshots: false
checkpoint:
  wall_interval: 300.0
kernel:
  type: wendland_c2
boundary:
  type: dynamic
integrator:
  cfl: 0.3
  type: predictor_corrector
wavemakers:
- x: 0.0
  spectrum: jonswap
  hm0: 0.05
  tp: 0.8969674065437481
  gamma: 3.3
  n_components: 25
  seed: 1
  ramp_periods: 1.0
  type: irregular_piston
probes:
- type: gauge
  name: g
  interval: 0.0224241851635937
  x:
  - 0.5235987755982989
  - 1.0471975511965979
  - 1.5707963267948968
terms:
- type: sponge
  x_start: 1.7802358370342166
  length: 0.942477796076938
  strength: 10.0
  power: 2.0
