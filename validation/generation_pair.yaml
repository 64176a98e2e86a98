# The bichromatic twin of the irregular-generation flume (validation/irregular_generation.py): the same
# flume (h = 0.2 m, 2.6 Lp, sponge over the last 0.9 Lp) and physics, the piston driven by a file of
# validation/generation_pair.py: the sea's peak component alone (peak.csv), its 1.5 fp component alone
# (short.csv), or both (pair.csv).  Does the short wave lose more when the longer one passes through it?
# The steady first-harmonic heights over the last 2 Tp at each gauge (docs/irregular.md, "Where the short
# components go"):
#   sphframe sweep validation/generation_pair.yaml \
#     --grid wavemakers.0.signal_file=generation_pair/pair.csv,generation_pair/short.csv,generation_pair/peak.csv \
#     --method recommended --method laminar:viscosity.type=laminar \
#     --metric gauge_harmonic:column=eta_x0.2618,period=0.89697,n_periods=2,name=P_025L \
#     --metric gauge_harmonic:column=eta_x0.5236,period=0.89697,n_periods=2,name=P_05L \
#     --metric gauge_harmonic:column=eta_x1.047,period=0.89697,n_periods=2,name=P_1L \
#     --metric gauge_harmonic:column=eta_x1.571,period=0.89697,n_periods=2,name=P_15L \
#     --metric gauge_harmonic:column=eta_x0.2618,period=0.59798,n_periods=3,name=S_025L \
#     --metric gauge_harmonic:column=eta_x0.5236,period=0.59798,n_periods=3,name=S_05L \
#     --metric gauge_harmonic:column=eta_x1.047,period=0.59798,n_periods=3,name=S_1L \
#     --metric gauge_harmonic:column=eta_x1.571,period=0.59798,n_periods=3,name=S_15L --metric wall_time \
#     --out validation/results/generation_pair --workers 2 --threads-per-worker 1
# (P_*: the peak's height 2a, target 19.76 mm; S_*: the short wave's, target 6.52 mm.)
name: generation_pair
dx: 0.01                       # m (h/20)
scene:
  - type: flume
    still_water_level: 0.2
    behind_paddle: 0.1
    segments:
      - {type: flat, length: 2.7227}     # 2.6 Lp
wavemakers:
  - {type: irregular_piston, x: 0.0, signal_file: generation_pair/pair.csv, tp: 0.89697, ramp_periods: 1}
terms:
  - {type: sponge, x_start: 1.7802, length: 0.9425, strength: 10.0, power: 2.0}
kernel: {type: wendland_c2}
h_factor: 1.1
boundary: {type: dynamic}
density_diffusion: 0.1
viscosity: {type: sps}
integrator: {type: predictor_corrector, cfl: 0.3}
probes:
  - {type: gauge, name: g, x: [0.2618, 0.5236, 1.047, 1.571], interval: 0.02242}
time:
  end: 8.0                     # s
  output_interval: 8.0
output: {snapshots: false}
