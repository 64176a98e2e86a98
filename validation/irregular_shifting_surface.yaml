# validation/irregular_shifting.yaml at Hm0/dx = 5 with the shifting's default surface threshold,
# div r < 1.5 (DualSPHysics' ShiftTFS in 2D: only the top layer left alone), beside the 1.9 of that file:
#   sphframe sweep validation/irregular_shifting_surface.yaml --out validation/results/irregular_shifting_surface
experiment: irregular_generation_r5.yaml
methods:
  shifting: ["terms=[{type: sponge, x_start: 1.7802358370342166, length: 0.942477796076938, strength: 10.0, power: 2.0}, {type: shifting, surface_divergence: 1.9}]"]
  shifting_surface15: ["terms=[{type: sponge, x_start: 1.7802358370342166, length: 0.942477796076938, strength: 10.0, power: 2.0}, {type: shifting, surface_divergence: 1.5}]"]
metrics: [wall_time, n_lost]
workers: 2
threads_per_worker: 1
