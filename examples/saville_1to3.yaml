# Case 3.1 of Didier & Neves (2010): Saville's impermeable 1:3 seawall on a 1:10 foreshore.
#
#   paddle --2.25 m flat-- 1:10 slope (Lr) --> toe (depth ds) -- 1:3 face (Ls) --> crest (Rc above SWL)
#   depth 3.0 m at the paddle; regular waves T = 4.73 s, H = 1.0 m (L = 23.4 m, kh = 0.81), made by a
#   piston of amplitude 0.624 m (half the linear Biesel stroke for H = 1.0 m: the run's metadata
#   `wavemaker_0` reports H = 0.9994 m).  Quadratic kernel, laminar + SPS, repulsive walls,
#   predictor-corrector, XSPH off, dx = 0.05 m, 50 s: the paper's settings.
#
# The four configurations of the paper's Table 1 (ds, Rc in m; Lr = (3 - ds) * 10, Ls = (ds + Rc) * 3
# follow from the segments).  Configuration 1 is the default; for the others pass:
#   2 (0.75, 1.00): --set scene.0.segments.2.to_freeboard=1.0
#   3 (1.50, 0.50): --set scene.0.segments.1.to_depth=1.5
#   4 (1.50, 1.00): --set scene.0.segments.1.to_depth=1.5 --set scene.0.segments.2.to_freeboard=1.0
# The overtopping section (`at: crest`) follows the crest: it stands at the crest's seaward edge,
# x = 2.25 + (3 - ds) * 10 + (ds + Rc) * 3:  1: 28.5, 2: 30.0, 3: 23.25, 4: 24.75 m, e.g.
#   sphframe run examples/saville_1to3.yaml --set scene.0.segments.1.to_depth=1.5
# and name that configuration's paper values (Table 2: mu, sigma x 1e-3 over waves 2-6, SPHysics at
# dx 0.05 m), which `sphframe analyse` prints beside the run's mu:
#   1: 61.2, 12.3 (the section's reference below)
#   2: --set probes.1.reference.mu=28.8e-3 --set probes.1.reference.sigma=2.8e-3 \
#      --set "probes.1.reference.source=Didier & Neves (2010) Table 2, configuration 2"
#   3: --set probes.1.reference.mu=66.2e-3 --set probes.1.reference.sigma=13.2e-3 \
#      --set "probes.1.reference.source=Didier & Neves (2010) Table 2, configuration 3"
#   4: --set probes.1.reference.mu=38.0e-3 --set probes.1.reference.sigma=9.4e-3 \
#      --set "probes.1.reference.source=Didier & Neves (2010) Table 2, configuration 4"
#
# Resolution: dx = 0.05 m is the paper's (about 19,400 fluid particles, 0.7 h per wave period on one
# 2008 core).
# Quick look: dx = 0.2 m (1,191 fluid particles), the whole 50 s, in 502 s (8.4 min) on one thread
# (measured 2026-12-24 with this file's settings, on the shared 2-core machine, load average 1.7 rising
# to 7.3 with tests beside it).  The first overtopping comes at t = 30.3 s and 4 whole waves follow it
# (mu = 18.9e-3 over waves 2-4: only indicative, 21 particle volumes in all; the paper saw dx
# sensitivity in configuration 2):
#   NUMBA_NUM_THREADS=1 sphframe run examples/saville_1to3.yaml --set dx=0.2 -o saville_quick.h5
#   sphframe analyse saville_quick.h5 --n2 4
# (dx = 0.1 m ran 15.9 of the 50 s in 12 min on one thread.)  Full run: not recorded with this file's
# settings at dx = 0.05 m; the recommended physics took 8,166 s on 2 threads there, 526 s at dx = 0.1 m
# (docs/validation.md, "Saville: the paper's Table 2 side by side", 2026-12-21/22).
#
# Flat length between paddle and slope: not given in the paper.  2.25 m is reconstructed from its
# particle counts (Table 1): with the same flat in every configuration our fill at dx = 0.05 gives
# 19,665 and 17,355 fluid particles for configurations 1 and 3, against 20,618 - 863 = 19,755 and
# 18,113 - 863 = 17,250 in the paper (within 1 %).  Physically it is also enough: the paddle's first
# evanescent mode decays as exp(-k1 x) with k1 = 0.99 1/m (k1 h = 2.96), so to 10 % by the slope.
# Trim or lengthen it with --set scene.0.segments.0.length=...
#
# Behind the crest the water falls into a reservoir (3 m drop, 5 m long), so overtopped water
# cannot flow back; the overtopping probe counts what crosses the crest's seaward edge.  Mean
# overtopping in the paper: volume between the 2nd and 6th waves reaching the structure.
# The flume then drains (its mean level falls 0.1-0.2 m by the 6th wave).  To return the water as
# a laboratory pump does, onto the surface between the flat's end and the 6 m gauge:
#   --set "scene.0.pump={intake: reservoir, outlet: [2.0, 5.5], rate: 0.3, placement: in_turn}"  # m, m, m^3/s/m
# It keeps the level at 6 m within 0.09 m.  With placement in_turn the wave at the toe keeps its height
# (configuration 3 at dx 0.1: 1.12 m against 1.13 m without the pump) and mu rises 22 %; the default
# placement, lowest, fills the troughs over the outlet (waves 3-6 % lower).  At dx 0.1, in_turn breaks
# the record of the gauge 0.5 m past the outlet into short waves (docs/records/validation.md, "the overtopped
# water returned by a pump" and "the pump's outlet in turn").  At dx 0.05 with the recommended physics
# and placement in_turn, mu / paper is 0.89 / 0.89 / 0.96 / 0.93 on configurations 1 / 2 / 3 / 4 (0.77 /
# 0.77 / 0.85 / 0.92 without the pump): returning the water closes half to three quarters of the gap
# on 1-3 and moves 4 by 1 % (docs/records/validation.md, "the paper's Table 2 side by side").
name: saville_1to3
dx: 0.05                       # m (paper); --set dx=0.1 for a quick look
sound_speed_coefficient: 16    # c0 = 16 sqrt(g 3.0) = 86.8 m/s (SPHysics beach cases; the paper's mean dt 1.3e-4 s)
scene:
  - type: flume
    still_water_level: 3.0     # m: 3.0 m deep at the paddle
    x0: 0.0                    # m: paddle face at rest
    behind_paddle: 1.0         # m of bed behind the paddle (> 0.624 m amplitude)
    segments:
      - {type: flat, length: 2.25, label: flat}                  # paddle to the foot of the foreshore
      - {type: slope, ratio: 10, to_depth: 0.75, label: foreshore}   # 1:10 up to the toe, ds = 0.75 m
      - {type: slope, ratio: 3, to_freeboard: 0.5, label: face}      # 1:3 face up to the crest, Rc = 0.5 m
      - {type: flat, length: 1.0, label: crest}
      - {type: vertical, height: -3.0, label: back}              # drop into the overtopping reservoir
      - {type: flat, length: 5.0, label: reservoir}
wavemakers:
  - type: piston
    x: 0.0                     # m
    period: 4.73               # s
    amplitude: 0.624           # m (the paper's piston amplitude = half the stroke)
    ramp_periods: 2            # half-cosine ramp over 9.46 s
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
  - {type: gauge, name: gauges, x: [1.5, 6.0, 12.0, 18.0], interval: 0.02}   # m; 1.5 m: the generated wave
  - {type: overtopping, name: overtopping, at: crest, interval: 0.01,     # the crest's seaward edge (28.5 m here)
     reference: {mu: 61.2e-3, sigma: 12.3e-3, waves: [2, 6],
                 source: "Didier & Neves (2010) Table 2, configuration 1"}}
  - {type: energy, interval: 0.1}
stability:
  # A particle driven through a repulsive wall by a breaking impact (or thrown out of the box) is
  # taken out and logged in the output's `lost` table instead of stopping a long run; more than
  # 0.1 % of the fluid lost still stops it.  `sphframe analyse` reports the lost volume.
  lost_particles: remove
time:
  end: 50.0                    # s (paper)
  output_interval: 0.5
