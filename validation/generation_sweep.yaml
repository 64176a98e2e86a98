# What makes the generated wave low?  The absorption flume's piston (h = 0.4 m, kh = 1.2, T = 1.2685 s,
# L = 2.094 m, target H = 0.08 m; docs/records/validation.md, "Wave absorption") with a sponge over its last
# wavelength, so that no wave comes back: the wave height at 0.2 L and 1 L over waves 2-4, per physics
# piece and dx.  Run through the sweep engine (docs/records/validation.md, "Generation deficit"):
#   sphframe sweep validation/generation_sweep.yaml --grid dx=0.05,0.025 --method recommended \
#     --method dd0:density_diffusion=0 --method artificial:viscosity.type=artificial \
#     --method repulsive:boundary.type=repulsive \
#     --metric gauge_height:column=eta_x0.42,n1=2,n2=4,name=H_02L \
#     --metric gauge_height:column=eta_x2.1,n1=2,n2=4,name=H_1L \
#     --metric wall_time --out validation/results/generation_sweep --workers 2 --threads-per-worker 1
name: generation_sweep
dx: 0.05                       # m (h/8)
scene:
  - type: flume
    still_water_level: 0.4
    behind_paddle: 0.2
    segments:
      - {type: flat, length: 5.236}      # 2.5 L
wavemakers:
  - {type: piston, x: 0.0, period: 1.2685, height: 0.08, ramp_periods: 1}
terms:
  - {type: sponge, x_start: 3.141, length: 2.095, strength: 10.0, power: 2.0}
kernel: {type: wendland_c2}
h_factor: 1.1
boundary: {type: dynamic}
density_diffusion: 0.1
viscosity: {type: sps}
integrator: {type: predictor_corrector, cfl: 0.3}
probes:
  - {type: gauge, name: g, x: [0.42, 2.1], interval: 0.03}
time:
  end: 8.88                    # s: 7 periods
  output_interval: 8.88
output: {snapshots: false}
