# 2D dam break in the geometry of Koshizuka & Oka (1996): a water column L = 0.146 m wide and
# 2L high at the left end of a tank 4L long.  Physics: the default preset, `recommended_h15` (Wendland
# C2, h = 1.5 sqrt(2) dx, laminar + SPS, dynamic walls of 5 layers, delta-SPH 0.1, predictor-corrector):
# at L/dx = 40 its front is 10.2 % RMS from Koshizuka & Oka's and the pressure at 0.4 s stays at the
# hydrostatic scale (-3.2 to +4.0 kPa), where the lighter `recommended` gives 11.4 % (-1.8 to +3.3 kPa)
# and the paper's physics (`--method paper`) 13.1 % and -26 to +42 kPa (docs/records/validation.md,
# "Beach and wall: the default physics").
# Run it, or have the validation script run it and
# compare the surge front with the data (Koshizuka & Oka 1996, Martin & Moyce 1952; it writes
# docs/figures/dam_break_front.png and validation/results/dam_break_front.csv):
#   sphframe run examples/dam_break_2d.yaml
#   python validation/dam_break.py --resolutions 40 --configs paper
# Quick look: the file as it is (L/dx = 40, 3,200 fluid particles, 0.4 s) is the full run: 150 s on one
# thread with this preset (174 s with `recommended`, 299 s with the paper's physics on a machine loaded
# 5-7; all 2026-12-24):
#   NUMBA_NUM_THREADS=1 sphframe run examples/dam_break_2d.yaml
# (docs/validation.md, "Dam break": the paper's physics at L/dx = 40 ran to t = 0.27 s in 54 s on one
# thread, the other core busy.)
name: dam_break_2d
dx: 0.00365            # m  (L/dx = 40)
sound_speed_coefficient: 20   # c0 = 20 sqrt(g * 0.292 m) = 33.9 m/s
scene:
  - type: tank
    lower: [0.0, 0.0]
    upper: [0.584, 0.438]
  - type: fluid_block
    lower: [0.0, 0.0]
    upper: [0.146, 0.292]
preset: recommended_h15   # the default; `--method paper` for the paper's physics (`sphframe presets`)
integrator: {type: predictor_corrector, cfl: 0.2}
probes:
  - {type: front, name: front, interval: 0.005, band: [0.0, 0.05]}
  - {type: energy, interval: 0.01}
time:
  end: 0.4             # s  (T = t sqrt(2g/L) = 4.6)
  output_interval: 0.02
