# Stress scene 1 of docs/stability.md: still water held for a long time (particle disorder, drift,
# wall penetration, pressure noise).  A 0.4 m x 0.45 m tank with 0.3 m of water (H/dx = 20),
# 10 s (about 40 sloshing periods of the tank's first mode would be needed to disturb a good method;
# a bad one drifts, clumps or penetrates well before).  Map it with validation/stability_maps.sh.
name: still_water_long
dx: 0.015                      # m (H/dx = 20: 540 fluid particles)
sound_speed_coefficient: 10    # c0 = 10 sqrt(g 0.3) = 17.2 m/s
scene:
  - type: tank
    lower: [0.0, 0.0]
    upper: [0.4, 0.45]
  - type: fluid_block
    lower: [0.0, 0.0]
    upper: [0.4, 0.3]
kernel: {type: quadratic}
viscosity: {type: sps}
boundary: {type: repulsive}
integrator: {type: predictor_corrector, cfl: 0.2}
probes:
  - {type: energy, interval: 0.05}
time:
  end: 10.0                    # s
  output_interval: 0.5         # s: the clump and noise measures read the snapshots
