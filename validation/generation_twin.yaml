# The regular twin of the irregular-generation flume (validation/irregular_generation.py): h = 0.2 m,
# a piston at the sea's peak period Tp = 0.897 s (kh = 1.2, L = 1.047 m), a sponge over the last 0.9 L of
# a 2.6 L flume, gauges at 0.25, 0.5, 1 and 1.5 L.  Does the regular wave reach its height, and how does
# that change with dx, with the height (H/dx, H/h) and with the physics pieces?  Run through the sweep
# engine (docs/irregular.md, "Why the irregular sea is low"):
#   sphframe sweep validation/generation_twin.yaml --grid dx=0.01,0.00714 \
#     --grid wavemakers.0.height=0.02,0.05 --method recommended --method laminar:viscosity.type=laminar \
#     --metric gauge_height:column=eta_x0.2618,n1=2,n2=4,name=H_025L \
#     --metric gauge_height:column=eta_x0.5236,n1=2,n2=4,name=H_05L \
#     --metric gauge_height:column=eta_x1.047,n1=2,n2=4,name=H_1L \
#     --metric gauge_height:column=eta_x1.571,n1=2,n2=4,name=H_15L --metric wall_time \
#     --out validation/results/generation_twin --workers 2 --threads-per-worker 1
name: generation_twin
dx: 0.01                       # m (h/20)
scene:
  - type: flume
    still_water_level: 0.2
    behind_paddle: 0.1
    segments:
      - {type: flat, length: 2.7227}     # 2.6 L
wavemakers:
  - {type: piston, x: 0.0, period: 0.89697, height: 0.02, ramp_periods: 1}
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
  end: 7.1758                  # s: 8 periods
  output_interval: 7.1758
output: {snapshots: false}
