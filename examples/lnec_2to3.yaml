# Case 3.2 of Didier & Neves (2010): the LNEC (CoMIBBs, HYDRALAB III) impermeable 2:3 seawall on a
# 1:20 beach, validated against free-surface elevations measured in LNEC's large flume.
#
#   paddle --10 m flat (1.15 m deep)-- 1:20 ramp 18.675 m --> toe (0.216 m deep) -- 2:3 face -->
#   crest 1.684 m above the floor (Rc = 0.534 m) -- reservoir
#   regular waves T = 3.79 s, H = 0.40 m (L = 12.0 m, kh = 0.60) from the paper's flexible paddle
#   (linear-theory velocity profile over the depth; stroke from H/S = tanh kh: 0.745 m).
#
# The laboratory flat is 35.74 m long; the paper (and this file) uses 10 m, having checked that the
# wave reaching the ramp is the same.  Gauges at 9.5, 10.0, 10.5 and 11.0 m from the ramp start
# (x = 19.5 ... 21.0 m here), compared with the measurements up to t = 31 s (after that the waves
# re-reflected by the paddle arrive).  Analyse them with sphframe.analysis.waves.zero_crossing
# (per-wave H and T) and harmonic_amplitudes (the main frequency and three harmonics, Table 5).
#
# Resolution: the paper's dx = 0.01292 m gives about 145,000 fluid particles (22 h per wave period
# on one 2008 core).
# Quick look (the waves at the gauges, not the overtopping): dx = 0.1 m (2,294 fluid particles) to
# t = 26 s in 413 s on one thread (measured 2026-12-24 with this file's settings, on the shared 2-core
# machine, load average 7-11 with other runs); 3-4 waves reach the gauges at 19.5-21 m, growing to
# 0.22-0.30 m (0.34-0.41 m on the flat at x = 5 m, for the 0.40 m made); nothing overtops by 26 s:
#   NUMBA_NUM_THREADS=1 sphframe run examples/lnec_2to3.yaml --set dx=0.1 --set time.end=26 -o lnec_quick.h5
#   sphframe analyse lnec_quick.h5 --n1 1 --n2 2
# Full runs (docs/validation.md, "LNEC 2:3 seawall" and "LNEC: the mean overtopping discharge"):
# dx = 0.04 m to t = 31 s took 63.6 min on one thread (2026-12-12); to 60 s, 1,978 s on two threads
# (dx = 0.06 m: 596 s); the paper's dx has not been run here.
# Mean overtopping in the paper: volume between the 2nd and 7th waves reaching the structure.
name: lnec_2to3
dx: 0.01292                    # m (paper)
sound_speed_coefficient: 16    # c0 = 16 sqrt(g 1.15) = 53.7 m/s (SPHysics beach cases)
scene:
  - type: flume
    still_water_level: 1.15    # m: 1.15 m deep at the paddle
    x0: 0.0                    # m
    behind_paddle: 0.6         # m (> 0.37 m paddle amplitude)
    segments:
      - {type: flat, length: 10.0, label: flat}                    # m (35.74 m in the laboratory)
      - {type: slope, ratio: 20, length: 18.675, label: ramp}      # 1:20 up to the toe, 0.216 m deep
      - {type: slope, ratio: "2:3", to_freeboard: 0.534, label: face}   # crest 1.684 m above the floor
      - {type: flat, length: 0.5, label: crest}
      - {type: vertical, height: -1.0, label: back}               # into the overtopping reservoir
      - {type: flat, length: 3.0, label: reservoir}
wavemakers:
  - type: flexible
    x: 0.0                     # m
    period: 3.79               # s
    height: 0.40               # m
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
  # 9.5, 10.0, 10.5, 11.0 m from the ramp start (x = 10.0 m)
  - {type: gauge, name: gauges, x: [19.5, 20.0, 20.5, 21.0], interval: 0.01}
  - {type: gauge, name: incident, x: [5.0], interval: 0.01}       # on the flat: the generated wave
  - {type: overtopping, name: overtopping, x: 29.8, interval: 0.01}   # crest start: 10 + 18.675 + 1.125 m
  - {type: energy, interval: 0.1}
stability:
  # A particle driven through a repulsive wall by a breaking impact (or thrown out of the box) is
  # taken out and logged in the output's `lost` table instead of stopping a long run; more than
  # 0.1 % of the fluid lost still stops it.  `sphframe analyse` reports the lost volume.
  lost_particles: remove
time:
  end: 60.0                    # s (paper)
  output_interval: 0.5
