# Case 3.3 of Didier & Neves (2010): a seawall crowned by a semicircular wave deflector (recurve
# wall).  No measurements exist; the case shows breaking, run-up, the deflected jet and its violent
# interaction with the run-down.
#
#   paddle --26 m flat (6.0 m deep)-- 1:3 ramp 21 m (rises 7 m: ends 1.0 m above the SWL) --
#   semicircular deflector 1.0 m high (radius 0.5 m, curling back seaward) -- lip -- crown
#   regular waves T = 5.2 s, H = 3.5 m (L = 34.0 m, kh = 1.11, H/L = 0.10: steep) from the paper's
#   flexible paddle (stroke from H/S = tanh kh: 4.35 m).
#
# Flat length between paddle and ramp: not given.  26 m is reconstructed from the paper's particle
# count (59,191 at dx = 0.06 m): the 1:3 ramp holds 54 m^2 of water, the rest is the flat at 6 m
# depth; with 26 m our fill gives 58,150 fluid particles (the paper's 59,191 include its wall
# particles).  It is also about
# 0.75 L, enough for the paddle's evanescent modes (k1 = 0.44 1/m) to die out.
#
# Resolution: dx = 0.06 m is the paper's (2.8 h per wave period on one 2008 core).
# Quick look: dx = 0.3 m (2,310 fluid particles) to t = 20 s, in 301 s on one thread (measured
# 2026-12-24 with this file's settings, on the shared 2-core machine, load average 7.5-8.4 from other
# runs): the first wave runs up the ramp and the deflector throws it up at t = 17.5 s (crudely: the
# deflector's radius is 1.7 dx, and the gauges read 1.2-1.7 m for the 3.5 m wave):
#   NUMBA_NUM_THREADS=1 sphframe run examples/recurve_wall.yaml --set dx=0.3 --set time.end=20 -o recurve_quick.h5
#   sphframe render recurve_quick.h5 --every 4 --xlim 36 50 --ylim 3 11      # PNGs in recurve_quick_frames/
# Full run: not recorded at dx = 0.06 m; dx = 0.1 m (about 21,000 fluid particles), 35 s, took 51.4 min
# on two threads with nothing else running (docs/validation.md, "Recurve wall", 2026-12-13).
name: recurve_wall
dx: 0.06                       # m (paper)
sound_speed_coefficient: 16    # c0 = 16 sqrt(g 6.0) = 122.8 m/s (SPHysics beach cases)
scene:
  - type: flume
    still_water_level: 6.0     # m: 6.0 m deep at the paddle
    x0: 0.0                    # m
    behind_paddle: 3.0         # m (> 2.18 m paddle amplitude at the still-water level)
    segments:
      - {type: flat, length: 26.0, label: flat}
      - {type: slope, ratio: 3, length: 21.0, label: ramp}            # to 7.0 m: 1.0 m above the SWL
      - {type: arc, radius: 0.5, angle: 180, start_direction: 0, label: deflector}   # 1.0 m high
      - {type: vertical, height: 0.2, label: lip}                      # the lip's seaward face
      - {type: flat, length: 1.5, label: crown}                        # top of the wall
    wall_top: 10.0             # m: the end wall behind the crown
wavemakers:
  - type: flexible
    x: 0.0                     # m
    period: 5.2                # s
    height: 3.5                # m
    ramp_periods: 2
# The paper's physics below.  Its quadratic kernel and repulsive walls damp waves by 25-35 % per
# wavelength (docs/records/validation.md, "Propagation loss"); for waves that keep their height use
#   --set kernel.type=wendland_c2 --set h_factor=1.1 --set boundary.type=dynamic --set density_diffusion=0.1
preset: paper          # the paper's physics, for comparison with the paper (`--method recommended`: the
                       # settings measured best for waves; `sphframe presets`)
kernel: {type: quadratic}
viscosity: {type: sps}
boundary: {type: repulsive}
integrator: {type: predictor_corrector, cfl: 0.2}
xsph_epsilon: 0.0
probes:
  - {type: gauge, name: gauges, x: [5.0, 15.0, 25.0, 35.0], interval: 0.02}   # m; 35 m: 3 m deep on the ramp
  - {type: overtopping, name: overtopping, x: 47.0, y_min: 8.0, interval: 0.01}   # over the lip
  - {type: energy, interval: 0.1}
stability:
  # A particle driven through a repulsive wall by a breaking impact (or thrown out of the box) is
  # taken out and logged in the output's `lost` table instead of stopping a long run; more than
  # 0.1 % of the fluid lost still stops it.  `sphframe analyse` reports the lost volume.
  lost_particles: remove
time:
  end: 35.0                    # s (paper)
  output_interval: 0.25
