# Stress scene 2 of docs/stability.md: a dam break hitting the far wall (impact, wall penetration,
# pressure spikes, spray).  Koshizuka & Oka's column (L = 0.146 m, 2L high, tank 4L long) at
# L/dx = 20; the surge reaches the far wall at t ~ 0.22 s and runs up it; 0.8 s takes in the
# impact, the run-up, the plunging fall back and its second impact.
name: dam_break_wall
dx: 0.0073                     # m (L/dx = 20: 800 fluid particles)
sound_speed_coefficient: 20    # c0 = 20 sqrt(g 0.292 m) = 33.9 m/s
scene:
  - type: tank
    lower: [0.0, 0.0]
    upper: [0.584, 0.438]
  - type: fluid_block
    lower: [0.0, 0.0]
    upper: [0.146, 0.292]
kernel: {type: quadratic}
viscosity: {type: sps}
boundary: {type: repulsive}
integrator: {type: predictor_corrector, cfl: 0.2}
probes:
  - {type: energy, interval: 0.01}
time:
  end: 0.8                     # s
  output_interval: 0.05        # s
