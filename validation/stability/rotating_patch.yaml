# Stress scene 3 (issue 12, docs/stability.md): the rotating square patch of Colagrossi (2005) and
# Le Touze et al. -- a free square of water, L = 1 m, set spinning as a rigid body at omega = 1 rad/s,
# no gravity, no wall.  Holding the rotation together needs a pressure that rises outwards from a
# negative minimum at the centre to 0 at the free surface, so the interior is in tension: the
# scene that shows the tensile instability (clumps and voids).  It starts at rho0 (p = 0), not with
# Colagrossi's series for the initial pressure, so the pressure field forms in the first acoustic
# times L/c0 = 0.1 s.  Run it with and without Monaghan's correction:
#   sphframe run validation/stability/rotating_patch.yaml
#   sphframe run validation/stability/rotating_patch.yaml --set 'terms=[{type: tensile_correction}]'
name: rotating_patch
dx: 0.02                  # m  (L/dx = 50, 2,500 particles)
gravity: [0.0, 0.0]       # m/s^2
sound_speed: 10.0         # m/s: 14 x the corners' speed omega L / sqrt(2)
domain:                   # m: the corners are flung out into four arms, 1.9 m from the centre by 3 s
  lower: [-3.0, -3.0]
  upper: [3.0, 3.0]
scene:
  - type: fluid_block
    lower: [-0.5, -0.5]
    upper: [0.5, 0.5]
    velocity: {type: rigid_rotation, omega: 1.0, centre: [0.0, 0.0]}   # rad/s, m
kernel: {type: cubic_spline}
viscosity: {type: sps}
integrator: {type: predictor_corrector, cfl: 0.2}
time:
  end: 3.0                # s  (omega t = 3 rad)
  output_interval: 0.05   # s
