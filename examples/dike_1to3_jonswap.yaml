# A smooth 1:3 dike under a JONSWAP sea, at laboratory scale: overtopping per wave (q, Pov, Vmax) beside
# EurOtop 2018 for the incident Hm0 and Tm-1,0 at the toe.
#
#   paddle --5.0 m flat (0.5 m deep)--> toe (x = 5.0 m) -- 1:3 face --> crest x = 6.65 m, 0.55 m above the
#   floor (Rc = 0.05 m) -- 0.3 m crest -- drop into the overtopping reservoir
#   JONSWAP Hm0 = 0.10 m, Tp = 1.6 s, gamma = 3.3 (Lp = 3.08 m at the paddle: kp h = 1.02), seed 1;
#   AWAS at the piston absorbs the waves the dike sends back (docs/records/validation.md, "Wave absorption").
#   Rc / Hm0 = 0.5, breaker parameter xi_m-1,0 = 1.9 for the target (2.1 for the measured incident
#   Hm0 0.097 m, Tm-1,0 1.56 s); EurOtop: most waves overtop (Pov 0.89).  At this dx a crest
#   at Rc = 0.15 m (Rc/Hm0 = 1.5) was not overtopped at all in 65 s (34 waves) where EurOtop expects
#   Pov = 0.35: docs/irregular.md, "The dike example".
#
# Run and analyse (the gauges at 3.4 / 3.72 / 4.2 m are a Mansard-Funke triple for Lp: x12 = Lp/10,
# x13 = Lp/4; the analysis separates the incident and the reflected sea with them and gives EurOtop the
# incident Hm0 and Tm-1,0):
#   sphframe run examples/dike_1to3_jonswap.yaml
#   sphframe analyse examples/dike_1to3_jonswap.h5 --reflection-gauges eta_x3.4,eta_x3.72,eta_x4.2
#
# Length and resolution: dx = 0.02 m (Hm0/dx = 5, h/dx = 25, 7,150 fluid particles); the file's 60 s
# hold about 31 waves at the toe (the toe gauge's zero down-crossings: mean period 1.68 s, from t = 7 s);
# 0.48 M particle-steps/s on one thread, 47 min (2788 s, measured 2026-12-20).  The opt-in validation run (>= 100 waves) is
# --set time.end=180.  Results: docs/irregular.md, "The dike example" (where the 47 min were recorded).
# The overtopped water stays in the reservoir (no pump): the flume's mean level falls as it overtops
# (the analysis script reports it).
# Quick look (the sea and the analysis, not the overtopping): dx = 0.04 m (1,722 fluid particles) to
# t = 30 s in 333 s on one thread (measured 2026-12-24 with this file's settings, on the shared 2-core
# machine, load average 5-7 with other runs); 16 waves reach the toe, with an incident Hm0 of 0.060 m
# (0.097 m at dx = 0.02 m), and none overtops:
#   NUMBA_NUM_THREADS=1 sphframe run examples/dike_1to3_jonswap.yaml --set dx=0.04 --set time.end=30 -o dike_quick.h5
#   sphframe analyse dike_quick.h5 --reflection-gauges eta_x3.4,eta_x3.72,eta_x4.2
# No quick look that overtops was found within 10 minutes on one thread: dx = 0.03 m reached t = 22.4 s
# in 11 min (load average 10-11) without a wave overtopping.
name: dike_1to3_jonswap
dx: 0.02                       # m
scene:
  - type: flume
    still_water_level: 0.5     # m: 0.5 m deep at the paddle and the toe
    x0: 0.0                    # m: paddle face at rest
    behind_paddle: 0.3         # m of bed behind the paddle (> the largest excursion, about 0.15 m)
    segments:
      - {type: flat, length: 5.0, label: flat}                   # paddle to the toe
      - {type: slope, ratio: 3, to_freeboard: 0.05, label: face}  # 1:3 face up to the crest, Rc = 0.05 m
      - {type: flat, length: 0.3, label: crest}
      - {type: vertical, height: -0.55, label: back}             # drop into the overtopping reservoir
      - {type: flat, length: 1.0, label: reservoir}
wavemakers:
  - type: irregular_piston
    x: 0.0                     # m
    spectrum: jonswap
    hm0: 0.10                  # m
    tp: 1.6                    # s
    gamma: 3.3
    seed: 1
    ramp_periods: 2            # of tp
    awas: {enabled: true}
# The recommended settings (docs/records/validation.md: waves keep their height over several wavelengths)
preset: recommended    # the lighter preset of the dike's record (the default is recommended_h15); the lines below are its settings
kernel: {type: wendland_c2}
h_factor: 1.1
boundary: {type: dynamic}
density_diffusion: 0.1
viscosity: {type: sps}
integrator: {type: predictor_corrector, cfl: 0.3}
probes:
  - {type: gauge, name: gauges, x: [1.0, 3.4, 3.72, 4.2, 5.0], interval: 0.02}   # m; 5.0 m: the toe
  - {type: overtopping, name: overtopping, x: 6.65, interval: 0.01}            # m: the crest's seaward edge
stability:
  lost_particles: remove       # a particle thrown out of the box is logged, not a stopped run
checkpoint:
  wall_interval: 300           # s of wall time: `sphframe run ... --resume` continues a cut run
time:
  end: 60.0                    # s
  output_interval: 1.0
