# A 1:20 beach with a vertical wall: regular waves shoaling up a plane beach (non-breaking at the
# gauges), reflected by a vertical wall standing in 0.15 m of water at its top.
#
#   paddle --1.0 m flat (0.60 m deep)-- 1:20 slope 9.0 m (rises 0.45 m) --> vertical wall at x = 10 m
#   (0.15 m deep at its toe); regular waves T = 1.5 s, H = 0.1 m from a piston (stroke from the linear
#   transfer function), ramped up over one period.
#
# Linear theory (sphframe.analysis.linear) at the four gauges x = 0.8 / 3 / 5 / 7 m:
#   depth h  = 0.60 / 0.50 / 0.40 / 0.30 m,  kh = 1.26 / 1.11 / 0.96 / 0.80
#   shoaling Ks = sqrt(cg0 / cg) = 1.000 / 1.001 / 1.011 / 1.037: H = 0.100 / 0.100 / 0.101 / 0.104 m
#   H/h at 7 m = 0.35, against the breaking limits H/h = 0.78 (McCowan) and 0.142 L tanh kh / h = 0.74
#   (Miche): the wave does not break seaward of 7 m.  (It steepens against the wall at 0.15 m.)
#
# The wall's reflection.  The wave's front travels at the linear group velocity cg(h(x)); it reaches
# the wall at tau_w = 7.57 s, and the reflected front is back at the gauges at 2 tau_w - tau(x) =
# 14.6 / 13.0 / 11.6 / 10.1 s (tau(x) = 0.57 / 2.14 / 3.58 / 5.07 s).  The run ends at 10.5 s; wave
# heights are the mean zero-crossing height of the whole waves between tau(x) + 1.5 T (the ramp of
# one period plus half a period) and min(2 tau_w - tau(x), 10.5 s): only incident waves
# (tests/test_beach_wall.py, docs/validation.md "Beach and wall: the default physics").
#
# Physics: the default preset, `recommended_h15` (Wendland C2, h = 1.5 sqrt(2) dx, laminar + SPS,
# dynamic walls of 5 layers, delta-SPH 0.1): 1.00 / 0.95 / 0.94 / 0.91 of linear shoaling at 0.8 / 3 /
# 5 / 7 m at dx = 0.025 m, every gauge within 10 %; the lighter `recommended` (h = 1.1 sqrt(2) dx) keeps
# 0.93 / 0.87 / 0.83 at 3 / 5 / 7 m and the paper's physics (`--method paper`) 0.78 / 0.59 / 0.42
# (docs/records/validation.md, "Beach and wall: the default physics", has every run).
#
# Resolution: dx = 0.025 m (h/24 at the paddle, H/dx = 4; 8,838 particles, 6,198 fluid): 670 s on one
# thread on a quiet machine, 1,454 s with the machine loaded 5-9 (2026-12-24).  Quick look, dx = 0.05 m
# (2,834 particles): 1.00 / 0.89 / 0.84 / 0.89 of linear, 475 s on one thread under that load (67 s
# with the paper's physics on a quieter machine):
#   NUMBA_NUM_THREADS=1 sphframe run examples/beach_wall.yaml --set dx=0.05 -o beach_wall_quick.h5
#   python validation/beach_wall.py beach_wall_quick.h5
name: beach_wall
dx: 0.025                      # m
sound_speed_coefficient: 10    # c0 = 10 sqrt(g 0.6) = 24.3 m/s
scene:
  - type: flume
    still_water_level: 0.6     # m: 0.6 m deep at the paddle
    x0: 0.0                    # m: paddle face at rest
    behind_paddle: 0.3         # m of bed behind the paddle (> the piston's amplitude)
    segments:
      - {type: flat, length: 1.0, label: flat}                  # paddle to the foot of the beach
      - {type: slope, ratio: 20, to_depth: 0.15, label: beach}  # 1:20 up to x = 10 m, 0.15 m deep
    wall_top: 1.2              # m: the vertical wall at the end of the beach, 0.6 m above the SWL
wavemakers:
  - type: piston
    x: 0.0                     # m
    period: 1.5                # s
    height: 0.1                # m (linear transfer function)
    ramp_periods: 1
preset: recommended_h15   # the default (`sphframe presets`)
integrator: {type: predictor_corrector, cfl: 0.2}
xsph_epsilon: 0.0
probes:
  - {type: gauge, name: gauges, x: [0.8, 3.0, 5.0, 7.0], interval: 0.02}   # m
  - {type: energy, interval: 0.1}
time:
  end: 10.5                    # s: before the wall's reflection reaches the 7 m gauge (10.1 s) plus its ramp
  output_interval: 0.5
